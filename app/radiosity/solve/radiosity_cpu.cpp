// The CPU reference radiosity stage end to end.
#include "radiosity/solve/radiosity_cpu.h"

#include <chrono>
#include <numbers>
#include <thread>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/mesh/contacts.h"
#include "radiosity/elements/element_gathering.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_textures.h"
#include "radiosity/solve/shooting/shooting.h"

namespace luz {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

uint64_t checkMatrixBudget(const Scene& scene, const RadiositySettings& settings, uint32_t n, uint32_t channels) {
    const uint64_t bytes = FormFactorMatrix::bytesFor(n, channels);
    if (settings.matrixBudgetBytes && bytes > settings.matrixBudgetBytes)
        throw Error(strf("%s: %s needs the full %u x %u form-factor matrix%s (%.1f MiB), above the memory budget of "
                         "%.1f MiB: use --solver progressive (O(N) memory) or fewer patches",
                         scene.source.string().c_str(), solverName(settings.solver), n, n,
                         channels == 3 ? " in three channels (tinted mirrors or glass)" : "", bytes / 1048576.0,
                         settings.matrixBudgetBytes / 1048576.0));
    return bytes;
}

std::vector<double> rowSums(std::span<const float> F, size_t n) {
    std::vector<double> sums(n, 0.0);
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
        double s = 0.0;
        for (size_t j = 0; j < n; ++j) s += double(F[i * n + j]);
        sums[i] = s;
    });
    return sums;
}

RadiosityProblem radiosityProblem(const Scene& scene, const PatchMesh& mesh, const DirectLightOptions& options,
                                  DirectLightStats* stats, const SkyOptions& sky, SkyStats* skyStats,
                                  std::span<const double> surfaceView, std::span<const double> specularSky) {
    RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    if (sky.radiance > 0.0) {
        // Rays (no hemicube rows to take it from) follow mirrors and glass as the rows do, cut by
        // the same --max-depth and --min-weight as the lights' mirror images.
        SpecularPathOptions specular;
        specular.maxDepth = options.mirrorBounces;
        specular.minWeight = options.minWeight;
        const std::shared_ptr<const SpecularPaths> paths =
            surfaceView.empty() ? makeSpecularPaths(scene, mesh, specular) : nullptr;
        const SkyLight light = surfaceView.empty() ? computeSkyLight(scene, mesh, sky, paths.get())
                                                   : skyLightFromView(mesh, sky, surfaceView, specularSky);
        for (size_t i = 0; i < problem.size(); ++i)
            problem.emission[i] += problem.rho[i] * (std::numbers::pi * sky.radiance * light.fraction[i]);
        // What came through mirrors and glass stays in the pixel pass's indirect part, as the
        // punctual lights' does (its sky rays stop at any surface).
        if (!light.throughSpecular.empty()) {
            if (problem.mirroredShot.empty()) problem.mirroredShot.assign(problem.size(), glm::dvec3(0.0));
            for (size_t i = 0; i < problem.size(); ++i)
                problem.mirroredShot[i] += problem.rho[i] * (std::numbers::pi * sky.radiance * light.throughSpecular[i]);
        }
        if (skyStats) *skyStats = light.stats;
    }
    if (scene.lights.empty()) return problem;
    const DirectLight direct = computeDirectLight(scene, mesh, options);
    problem.addDirectIrradiance(direct.irradiance, direct.mirrored);
    if (stats) *stats = direct.stats;
    return problem;
}

SegmentClearFn elementRowSegmentTest(const Scene& scene, const RadiositySettings& settings) {
    return settings.fallbackRays || settings.solver != Solver::progressive ? sceneSegmentTest(scene) : SegmentClearFn{};
}

RadiositySolution solveElementsCpu(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings) {
    HemicubeSettings hemicubeSettings;
    hemicubeSettings.resolution = settings.hemicube;
    const auto rows = cpuElementRows(mesh, hemicubeSettings, elementRowSegmentTest(scene, settings),
                                     elementSpecularPaths(scene, settings));
    return solveElements(scene, mesh, settings, *rows);
}

SpecularPathsFn elementSpecularPaths(const Scene& scene, const RadiositySettings& settings) {
    const SpecularPathOptions specular = settings.specular;
    return [&scene, specular](const PatchMesh& elements) { return makeSpecularPaths(scene, elements, specular); };
}

DirectLightOptions directLightOptions(const RadiositySettings& settings) {
    DirectLightOptions options = settings.directLight;
    options.mirrorBounces = settings.specular.maxDepth;
    options.minWeight = settings.specular.minWeight;
    return options;
}

RadiosityBound solutionBound(const Scene& scene, const RadiosityProblem& problem, const SpecularPathOptions& specular,
                             double skyRadiance) {
    const PassingSurfaces passing{extendedRowBound(scene, specular), passingAlbedo(scene)};
    return withSky(radiosityBound(problem, passing), skyRadiance);
}

ElementProblemFn elementProblemFn(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings,
                                  DirectLightStats* directStats, SkyStats* skyStats, RadiosityBound* bound) {
    return [&scene, &mesh, settings, directStats, skyStats, bound](PatchMesh& elements) {
        // Children's own texture means (their parent's until now): rho and E of each element.
        if (!elements.texturing.empty() && elements.size() != mesh.size()) texturePatches(scene, elements);
        RadiosityProblem problem = radiosityProblem(scene, elements, directLightOptions(settings), directStats, settings.sky, skyStats);
        if (bound) *bound = solutionBound(scene, problem, settings);
        return problem;
    };
}

ElementOptions elementSolveOptions(const Scene& scene, const RadiositySettings& settings) {
    ElementOptions options = settings.elements;
    // Children re-gather from the main shooters by shadow rays (ray_factors.h).
    if (!options.regatherRays) options.regatherRays = sceneSegmentTest(scene);
    options.prefetch = 2 * std::max(1u, std::thread::hardware_concurrency());
    if (settings.matrixBudgetBytes) options.cacheBytes = settings.matrixBudgetBytes;
    return options;
}

RadiositySolution solveElements(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings,
                                ElementRowSource& rows, const ElementGatherFn& gather) {
    RadiositySolution out;
    const ElementProblemFn problemFor =
        elementProblemFn(scene, mesh, settings, &out.directLight, &out.sky, &out.bound);
    if (settings.solver != Solver::progressive) {
        // Jacobi, Gauss-Seidel, direct: a patches x elements matrix (element_gathering.h).
        if (settings.solver == Solver::direct && mesh.size() > kDirectSolverMaxPatches)  // before any hemicube
            throw Error(strf("%s: the direct solver handles at most %u patches (elements: the P x P patch system); "
                             "this scene has %zu: use --solver jacobi, gauss-seidel or progressive, or fewer patches",
                             scene.source.string().c_str(), kDirectSolverMaxPatches, mesh.size()));
        ElementGatherOptions options;
        options.subdivision = settings.elements.subdivision;
        options.maxPasses = settings.elements.maxPasses;
        options.matrixBudgetBytes = settings.matrixBudgetBytes;
        options.source = scene.source.string();
        const auto t0 = std::chrono::steady_clock::now();
        auto elements = std::make_shared<ElementSolution>(solveElementsGathering(
            mesh, rows, problemFor, gather ? gather : cpuElementGather(settings.solver), settings.solve, options));
        const double total = secondsSince(t0);
        out.formFactorSeconds = elements->rowSeconds;
        out.solveSeconds = total - elements->rowSeconds;
        out.matrixBytes = ElementMatrix::bytesFor(mesh.size(), elements->elements.size());
        out.result = elements->result;
        out.elements = std::move(elements);
        return out;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const ElementOptions options = elementSolveOptions(scene, settings);  // its BVH counts in the time
    auto elements = std::make_shared<ElementSolution>(solveElements(mesh, rows, problemFor, settings.solve, options));
    const double total = secondsSince(t0);
    out.formFactorSeconds = elements->rowSeconds;
    out.solveSeconds = total - elements->rowSeconds;
    out.matrixBytes = std::min<uint64_t>(options.cacheBytes, uint64_t(mesh.size()) * elements->elements.size() * 4);
    out.result = elements->result;
    out.elements = std::move(elements);
    return out;
}

RadiositySolution solveRadiosityCpu(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings) {
    if (settings.useElements()) return solveElementsCpu(scene, mesh, settings);
    RadiositySolution out;
    HemicubeSettings hemicubeSettings;
    hemicubeSettings.resolution = settings.hemicube;
    // Mirrors and glass pass light on (extended form factors, specular_paths.h): its BVH counts in
    // the form factors' time.
    const auto tPaths = std::chrono::steady_clock::now();
    const HemicubeCpu hemicube(mesh, hemicubeSettings, makeSpecularPaths(scene, mesh, settings.specular));
    const double pathSeconds = secondsSince(tPaths);
    const uint32_t n = uint32_t(mesh.size());

    if (settings.solver == Solver::progressive) {
        // Thread-safe: rows are made in parallel on a cache miss (ProgressiveOptions::prefetch).
        FormFactorRowFn rowFn =
            shootingRowFn(mesh, hemicube, settings.fallbackRays ? sceneSegmentTest(scene) : SegmentClearFn{});
        double rowSeconds = pathSeconds;
        ProgressiveOptions progressive;
        progressive.channels = hemicube.channels();
        progressive.rowBound = hemicube.specularPaths() ? hemicube.specularPaths()->rowBound() : 1.0;
        if (settings.matrixBudgetBytes) progressive.cacheBytes = settings.matrixBudgetBytes;
        // Eight rows a thread per miss: rows differ in cost (a shooter facing the cluttered part
        // of a model draws more), and with two a thread one slow row left the other core idle
        // (a 2 000-patch assembly: form factors about 10 % faster in wall time, same CPU time).
        progressive.prefetch = 8 * std::max(1u, std::thread::hardware_concurrency());
        progressive.rowSeconds = &rowSeconds;
        const auto t0 = std::chrono::steady_clock::now();
        // Where they fit the cache, every row is made first (in parallel), so that no receiver
        // gathers more than its hemisphere over all shooters (shot_balance.h), and with each
        // patch's view of the surfaces for its sky fraction (sky_light.h). Nearly every patch of a
        // closed scene shoots before the solve stops, so this makes few rows the lazy cache would
        // not. Beyond the cache rows are made as shots need them, unbalanced (docs/stability.md).
        std::vector<float> rows;
        std::vector<double> view, specularSky;
        const uint64_t matrixBytes = FormFactorMatrix::bytesFor(n, progressive.channels);
        if (shootingRowsBytes(hemicube, n) <= progressive.cacheBytes) {
            // A patch that neither emits nor reflects never shoots: its row is left out of the
            // receivers' sums (the device makes no hemicube for it).
            rows = shootingRows(mesh, hemicube, settings.fallbackRays ? sceneSegmentTest(scene) : SegmentClearFn{}, view,
                                &specularSky, &out.shotBalance, RadiosityProblem::fromScene(scene, mesh).canShoot());
            rowSeconds = pathSeconds + secondsSince(t0);
            const size_t rowSize = size_t(progressive.channels) * n;
            rowFn = [&rows, rowSize](uint32_t i, std::span<float> row) {
                std::copy_n(rows.begin() + ptrdiff_t(i * rowSize), rowSize, row.begin());
            };
            progressive.cacheBytes = 0;  // served from `rows`
            progressive.prefetch = 1;
        }
        const RadiosityProblem problem =
            radiosityProblem(scene, mesh, directLightOptions(settings), &out.directLight, settings.sky, &out.sky, view,
                             specularSky);
        out.bound = solutionBound(scene, problem, settings);
        out.emission = problem.emission;
        out.mirroredShot = problem.mirroredShot;
        out.result = solveProgressive(rowFn, problem, settings.solve, progressive);
        const double total = secondsSince(t0);
        out.formFactorSeconds = rowSeconds;
        out.solveSeconds = total - rowSeconds;
        out.matrixBytes = rows.empty() ? std::min<uint64_t>(progressive.cacheBytes, matrixBytes) : matrixBytes;
        return out;
    }

    const uint64_t bytes = checkMatrixBudget(scene, settings, n, hemicube.channels());
    auto t0 = std::chrono::steady_clock::now();
    FormFactorMatrix F;
    F.n = n;
    F.channels = hemicube.channels();
    std::vector<double> surfaceView;  // the row sums, plus what specular surfaces absorbed
    std::vector<double> specularSky;  // the rows' sky through mirrors and glass
    F.values = hemicube.formFactorMatrix(&surfaceView, F.channels, &specularSky);
    out.formFactorSeconds = pathSeconds + secondsSince(t0);
    out.matrixBytes = bytes;
    const RadiosityProblem problem = radiosityProblem(scene, mesh, directLightOptions(settings), &out.directLight, settings.sky,
                                                      &out.sky, surfaceView, specularSky);
    out.bound = solutionBound(scene, problem, settings);
    out.emission = problem.emission;
    out.mirroredShot = problem.mirroredShot;
    t0 = std::chrono::steady_clock::now();
    switch (settings.solver) {
        case Solver::jacobi: out.result = solveJacobi(F, problem, settings.solve); break;
        case Solver::gaussSeidel: out.result = solveGaussSeidel(F, problem, settings.solve); break;
        case Solver::direct: out.result = solveDirect(F, problem); break;
        case Solver::progressive: break;
    }
    out.solveSeconds = secondsSince(t0);
    return out;
}

}  // namespace luz
