// luz view's sliced radiosity solve (see live_solver.h).
#include "view/live_solver.h"

#include <algorithm>
#include <span>
#include <cmath>
#include <thread>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/progressive_stepper.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/light/indirect_light.h"

namespace luz::view {
namespace {

using Clock = std::chrono::steady_clock;

HemicubeSettings hemicubeSettings(uint32_t resolution) {
    HemicubeSettings s;
    s.resolution = resolution;
    return s;
}

uint32_t sweepLimit(const SolveOptions& o) { return o.maxIterations ? o.maxIterations : kDefaultMaxSweeps; }

// The lights' first shot as luz render makes it: their images in planar mirrors and their light
// rays follow the ray pass's --max-depth and --min-weight (radiosity_cpu.h directLightOptions).
DirectLightOptions mirrorImageOptions(const LiveSolverSettings& settings) {
    DirectLightOptions options;
    options.mirrorBounces = settings.specular.maxDepth;
    options.minWeight = settings.specular.minWeight;
    options.caustics.raysPerPatch = settings.causticRays;
    return options;
}

}  // namespace

double solveSliceMs(double minSliceMs, double otherFrameMs, double share) {
    share = std::clamp(share, 0.0, 0.95);
    return std::clamp(otherFrameMs * share / (1.0 - share), minSliceMs, std::max(minSliceMs, kMaxSliceMs));
}

LiveSolver::LiveSolver(const Scene& scene, const PatchMesh& mesh, const LiveSolverSettings& settings)
    : scene_(scene),
      mesh_(mesh),
      settings_(settings),
      problem_(radiosityProblem(scene, mesh, mirrorImageOptions(settings), nullptr, settings.sky)),
      baseEmission_(RadiosityProblem::fromScene(scene, mesh).emission),
      hemicube_(mesh, hemicubeSettings(settings.hemicube), makeSpecularPaths(scene, mesh, settings.specular)),
      rowFn_(shootingRowFn(mesh, hemicube_)) {
    const uint32_t n = uint32_t(mesh.size());
    // What punctual lights deliver as a first shot (rho H) stays when emitters are rescaled.
    directPart_.resize(n);
    for (uint32_t i = 0; i < n; ++i) directPart_[i] = problem_.emission[i] - baseEmission_[i];
    if (settings.solver == Solver::progressive) {
        B_ = problem_.emission;  // shown while the rows are made
        if (shootingRowsBytes(hemicube_, n) <= settings.memoryBudgetBytes) {
            builder_ = std::make_unique<ShootingRowsBuilder>(mesh, hemicube_, SegmentClearFn{}, problem_.canShoot());
        } else {
            startShooting(rowFn_, settings.memoryBudgetBytes, 2 * std::max(1u, std::thread::hardware_concurrency()));
        }
    } else if (settings.solver == Solver::jacobi) {
        RadiositySettings check;
        check.solver = settings.solver;
        check.matrixBudgetBytes = settings.memoryBudgetBytes;
        checkMatrixBudget(scene, check, n, hemicube_.channels());
        F_.n = n;
        F_.channels = hemicube_.channels();
        F_.values.assign(F_.channels * size_t(n) * n, 0.0f);
        B_ = problem_.emission;
    } else {
        throw UsageError(std::string("luz view solves live with --solver progressive or jacobi, not ") +
                         solverName(settings.solver));
    }
}

LiveSolver::~LiveSolver() = default;

void LiveSolver::startShooting(const FormFactorRowFn& rows, uint64_t cacheBytes, uint32_t prefetch) {
    ProgressiveOptions progressive;
    progressive.cacheBytes = cacheBytes;
    progressive.prefetch = prefetch;
    progressive.channels = hemicube_.channels();
    progressive.rowBound = hemicube_.specularPaths() ? hemicube_.specularPaths()->rowBound() : 1.0;
    stepper_ = std::make_unique<ProgressiveStepper>(rows, problem_, settings_.solve, progressive);
}

bool LiveSolver::done() const { return stepper_ ? stepper_->done() : jacobiDone_; }

bool LiveSolver::step(std::chrono::duration<double> budget) {
    if (paused_ || done()) return false;
    const auto t0 = Clock::now();
    const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(budget);
    bool changed = false;
    if (builder_) {
        // Rows a batch at a time (one per thread), at least one batch a slice, until the budget is spent.
        const size_t n = builder_->size();
        const size_t batch = std::max<size_t>(1, 2 * std::thread::hardware_concurrency());
        do {
            const size_t end = std::min(n, builderRows_ + batch);
            builder_->make(builderRows_, end);
            builderRows_ = end;
        } while (builderRows_ < n && Clock::now() < deadline);
        if (builderRows_ == n) {
            balance_ = builder_->finish();
            rows_ = std::move(builder_->rows());
            builder_.reset();
            const size_t rowSize = size_t(hemicube_.channels()) * n;
            startShooting(
                [this, rowSize](uint32_t i, std::span<float> row) {
                    std::copy_n(rows_.begin() + ptrdiff_t(i * rowSize), rowSize, row.begin());
                },
                0, 1);  // served from rows_
        }
        matrixSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (builder_) {
        // Still making rows: nothing shown changed.
    } else if (stepper_) {
        changed = stepper_->step(std::numeric_limits<uint32_t>::max(), deadline) > 0 || stepper_->done();
    } else if (matrixRows_ < F_.n) {
        // Rows of F a batch at a time (one per thread), until the budget is spent.
        const uint32_t n = F_.n;
        const size_t batch = std::max<size_t>(1, 2 * std::thread::hardware_concurrency());
        while (matrixRows_ < n && Clock::now() < deadline) {
            const size_t end = std::min<size_t>(n, matrixRows_ + batch);
            tbb::parallel_for(matrixRows_, end, [&](size_t i) {
                std::array<std::span<float>, 3> rows;
                for (uint32_t c = 0; c < F_.channels; ++c)
                    rows[c] = std::span<float>(F_.values.data() + (c * size_t(n) + i) * n, n);
                hemicube_.formFactorRow(uint32_t(i), rows);
            });
            matrixRows_ = end;
        }
        if (matrixRows_ == n) q_ = reflectedFractionBound(F_, problem_);
        matrixSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    } else {
        // One sweep per slice, so each iteration is shown; the same stop rule as solveJacobi.
        const auto s0 = Clock::now();
        residual_ = jacobiSweep(F_, problem_, B_, next_);
        if (errorBound(residual_, q_) < settings_.solve.tolerance || sweeps_ >= sweepLimit(settings_.solve) || !std::isfinite(residual_)) {
            jacobiDone_ = true;
        } else {
            B_.swap(next_);
            ++sweeps_;
        }
        sweepSeconds_ += std::chrono::duration<double>(Clock::now() - s0).count();
        changed = true;
    }
    stepSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    if (done() && !boundsChecked_) {
        // The bounds physics gives, as luz render checks them (radiosity/solve/physical_bounds.h): a
        // violation is a bug, so the window stops with it (exit 1) rather than show it.
        boundsChecked_ = true;
        const double bound = stepper_ ? stepper_->result().errorBound : errorBound(residual_, q_);
        checkPhysicalBounds(radiosity(), solutionBound(scene_, problem_, settings_.specular, settings_.sky.radiance), bound,
                            scene_.source.string(), std::string(stepper_ ? "progressive" : "jacobi") + " solve in the window (CPU)",
                            "patch");
    }
    return changed;
}

void LiveSolver::restart() {
    boundsChecked_ = false;
    ++restarts_;
    // The overlay's solve time is this solve's: the earlier runs' is set aside (the form factors,
    // kept and reused, are counted over the whole run).
    solveSecondsBefore_ = stepper_ ? stepSeconds_ - (rows_.empty() ? stepper_->rowSeconds() : matrixSeconds_) : 0.0;
    sweepSeconds_ = 0.0;
    if (stepper_) {
        stepper_->setEmission(problem_.emission);
        return;
    }
    B_ = problem_.emission;
    if (builder_) return;  // the stepper starts from problem_ once the rows are made
    sweeps_ = 0;
    residual_ = 1.0;
    jacobiDone_ = false;
}

void LiveSolver::setEmissionScale(const std::vector<float>& perMaterial) {
    emissionScale_ = perMaterial;
    for (size_t i = 0; i < mesh_.size(); ++i) {
        const uint32_t m = mesh_.patches[i].material;
        problem_.emission[i] = baseEmission_[i] * double(m < perMaterial.size() ? perMaterial[m] : 1.0f) + directPart_[i];
    }
    restart();
}

std::vector<glm::dvec3> LiveSolver::radiosity() const { return stepper_ ? stepper_->displayRadiosity() : B_; }

std::vector<glm::dvec3> LiveSolver::indirectRadiosity() const {
    return radiosityWithoutDirect(scene_, mesh_, radiosity(), problem_.emission, problem_.mirroredShot, settings_.hemicube,
                                  nullptr, emissionScale_);
}

LiveSolverStats LiveSolver::stats() const {
    LiveSolverStats s;
    s.solver = solverName(settings_.solver);
    s.patches = mesh_.size();
    s.paused = paused_;
    s.restarts = restarts_;
    s.done = done();
    if (builder_ || stepper_) {
        s.measureName = "unshot fraction";
        s.rowsMade = builderRows_;
        s.formFactorSeconds = matrixSeconds_;
        s.solveSeconds = 0.0;
    }
    if (builder_) return s;  // making rows: no shot yet
    if (stepper_) {
        s.receiversAboveHemisphere = balance_.receiversAbove;
        s.iterations = stepper_->shots();
        s.measureName = "unshot fraction";
        s.measure = stepper_->unshotFraction();
        s.converged = s.measure < settings_.solve.tolerance;
        if (s.done) s.message = stepper_->result().message;
        if (rows_.empty()) {  // rows as shots need them
            s.rowsMade = stepper_->rowsMade();
            s.rowsRemade = stepper_->rowsRemade();
            s.formFactorSeconds = stepper_->rowSeconds();
        }
        s.solveSeconds = std::max(0.0, stepSeconds_ - s.formFactorSeconds - solveSecondsBefore_);
    } else {
        s.iterations = sweeps_;
        s.measureName = "error bound";
        s.measure = errorBound(residual_, q_);
        s.converged = jacobiDone_ && s.measure < settings_.solve.tolerance;
        s.rowsMade = matrixRows_;
        s.matrixRows = matrixRows_;
        s.formFactorSeconds = matrixSeconds_;
        s.solveSeconds = sweepSeconds_;
        if (s.done) {
            SolveResult r;
            r.solver = "jacobi";
            r.iterations = sweeps_;
            describeBoundedStop(r, settings_.solve.tolerance, residual_, q_);
            s.message = r.message;
        }
    }
    return s;
}

}  // namespace luz::view
