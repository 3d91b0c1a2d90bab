// luz view's patches-and-elements mode, in slices (see element_view.h).
#include "view/element_view.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/elements/element_stepper.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/light/indirect_light.h"
#include "raytrace/light/sky_light.h"
#include "render/raster/raster_mesh.h"
#include "view/scene_pass.h"

namespace luz::view {
namespace {

using Clock = std::chrono::steady_clock;

// luz render --device cpu's settings for the same options (render_command.cpp's radiosity stage).
RadiositySettings radiositySettings(const Scene& scene, const RenderOptions& o) {
    RadiositySettings s;
    s.solver = o.solver;
    s.hemicube = o.hemicube;
    s.solve.tolerance = o.tolerance;
    s.solve.maxIterations = o.maxIterations;
    s.sky.radiance = skyRadianceFor(scene, o.sky);
    if (o.memoryBudget) s.matrixBudgetBytes = o.memoryBudget;
    s.elements.subdivision.threshold = o.subdivideThreshold;
    s.elements.subdivision.minElementSize = o.minElementSize;
    s.specular = {o.maxDepth, o.minWeight};
    s.directLight.caustics.raysPerPatch = o.causticRays;
    return s;
}

}  // namespace

ElementLiveSolve::ElementLiveSolve(const Scene& scene, const PatchMesh& mesh, const RenderOptions& options)
    : scene_(scene), mesh_(mesh), settings_(radiositySettings(scene, options)) {
    if (settings_.solver != Solver::progressive)
        throw UsageError(strf("%s: luz view's adaptive subdivision (patches and elements) needs --solver progressive, not %s",
                              scene.source.string().c_str(), solverName(settings_.solver)));
    HemicubeSettings hemicube;
    hemicube.resolution = settings_.hemicube;
    const SpecularPathOptions specular = settings_.specular;
    rows_ = cpuElementRows(mesh, hemicube, {}, [&scene, specular](const PatchMesh& elements) {
        return makeSpecularPaths(scene, elements, specular);
    });
    const ElementProblemFn base = elementProblemFn(scene, mesh, settings_);
    // The sliders scale what the scene's emitters emit, the texture's emission included (the
    // elements' own texture means), never the punctual lights' or the sky's first shots.
    problemFor_ = [this, base](PatchMesh& elements) {
        RadiosityProblem p = base(elements);
        if (!scale_.empty()) {
            const std::vector<glm::dvec3> emitted = RadiosityProblem::fromScene(scene_, elements).emission;
            for (size_t i = 0; i < p.size(); ++i) {
                const uint32_t m = elements.patches[i].material;
                const double s = m < scale_.size() ? double(scale_[m]) : 1.0;
                p.emission[i] += emitted[i] * (s - 1.0);
            }
        }
        bound_ = solutionBound(scene_, p, settings_);
        return p;
    };
    restart();
    restarts_ = 0;
}

ElementLiveSolve::~ElementLiveSolve() = default;

void ElementLiveSolve::restart() {
    ++restarts_;
    if (stepper_) rowsBefore_ += stepper_->rowsMade(), rowSecondsBefore_ += stepper_->rowSeconds();
    stepSeconds_ = 0.0;  // the panel's "this solve" is the new solve's (it added up over restarts)
    stepper_.reset();
    message_.clear();
    boundsChecked_ = false;
    stepper_ = std::make_unique<ElementStepper>(mesh_, *rows_, problemFor_, settings_.solve, elementSolveOptions(scene_, settings_));
    meshVersion_ = stepper_->meshVersion();
    rebuildFrame(true);
    pending_ = Change::mesh;
}

void ElementLiveSolve::setEmissionScale(const std::vector<float>& perMaterial) {
    scale_ = perMaterial;
    restart();
}

bool ElementLiveSolve::done() const { return stepper_->done(); }

uint32_t ElementLiveSolve::passes() const { return stepper_->passes(); }

ElementLiveSolve::Change ElementLiveSolve::step(std::chrono::duration<double> budget) {
    if (!paused_ && !stepper_->done() && budget.count() > 0.0) {
        const auto t0 = Clock::now();
        const bool changed = stepper_->step(std::numeric_limits<uint32_t>::max(),
                                            t0 + std::chrono::duration_cast<Clock::duration>(budget));
        stepSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
        if (changed || stepper_->done()) {
            const bool split = stepper_->meshVersion() != meshVersion_;
            meshVersion_ = stepper_->meshVersion();
            rebuildFrame(split);
            if (split) pending_ = Change::mesh;
            else if (pending_ == Change::none) pending_ = Change::radiosity;
        }
        if (stepper_->done() && message_.empty()) message_ = stepper_->solution().result.message;
        if (stepper_->done() && !boundsChecked_) {
            // As LiveSolver and luz render: a value outside what physics allows is a bug, and the
            // window stops with it rather than show it.
            boundsChecked_ = true;
            const ElementSolution solution = stepper_->solution();
            const std::string label = "progressive solve over elements in the window (CPU)";
            checkPhysicalBounds(solution.result.radiosity, bound_, solution.result.errorBound, scene_.source.string(),
                                label, "patch");
            checkPhysicalBounds(solution.elementRadiosity, bound_, solution.result.errorBound, scene_.source.string(),
                                label, "element");
        }
    }
    return std::exchange(pending_, Change::none);
}

ElementFrame ElementLiveSolve::frameOf(const std::vector<glm::dvec3>& b) const {
    const ElementMesh& e = stepper_->elements();
    ElementFrame f;
    f.display = elementDisplay(e, b);
    // The slider's scale of the texture's own emission is taken away with it.
    if (!e.mesh.texturing.empty()) f.vertexH = elementDisplay(e, patchIrradiance(e.mesh, b, scale_)).vertexRadiosity;
    return f;
}

void ElementLiveSolve::rebuildFrame(bool meshChanged) {
    std::vector<uint32_t> outline = std::move(frame_.outlineEdges);
    frame_ = frameOf(stepper_->displayRadiosity());
    frame_.outlineEdges = meshChanged ? patchEdgeIndices(frame_.display.mesh) : std::move(outline);
}

ElementFrame ElementLiveSolve::indirectFrame() const {
    const ElementSolution s = stepper_->solution();
    ElementFrame f = frameOf(elementRadiosityWithoutDirect(scene_, mesh_, s, settings_.hemicube, nullptr, scale_));
    f.outlineEdges = frame_.outlineEdges;
    return f;
}

LiveSolverStats ElementLiveSolve::stats() const {
    LiveSolverStats s;
    s.solver = "progressive";
    s.patches = mesh_.size();
    s.iterations = uint32_t(std::min<uint64_t>(stepper_->shots(), UINT32_MAX));
    s.measureName = "unshot fraction";
    s.measure = stepper_->unshotFraction();
    s.done = stepper_->done();
    s.converged = s.done && s.measure < settings_.solve.tolerance;
    s.paused = paused_;
    // Rows are over the current elements: a restart makes them again (from one element per patch).
    s.rowsMade = rowsBefore_ + stepper_->rowsMade();
    s.rowsRemade = rowsBefore_;
    s.restarts = restarts_;
    s.formFactorSeconds = rowSecondsBefore_ + stepper_->rowSeconds();
    s.solveSeconds = std::max(0.0, stepSeconds_ - stepper_->rowSeconds());  // this solve's, less its rows
    s.message = message_;
    return s;
}

ElementFrame solveElementView(const Scene& scene, const PatchMesh& mesh, const RenderOptions& options,
                              const std::vector<float>& emissionScale) {
    ElementLiveSolve solve(scene, mesh, options);
    if (!emissionScale.empty()) solve.setEmissionScale(emissionScale);
    while (!solve.done()) solve.step(std::chrono::hours(1));
    log::info(strf("patches and elements: %zu elements on %zu patches after %u subdivision pass(es); %s",
                   solve.frame().display.mesh.size(), mesh.size(), solve.passes(), solve.stats().message.c_str()));
    return solve.frame();
}

}  // namespace luz::view
