// The radiosity stage on the Vulkan device.
#include "radiosity/solve/radiosity_gpu.h"

#include <algorithm>
#include <chrono>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/elements/element_solver_gpu.h"
#include "radiosity/elements/element_jacobi_gpu.h"
#include "radiosity/elements/element_rows_gpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/form_factors/gpu/hemicube_specular_gpu.h"
#include "radiosity/solve/jacobi_gpu.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "shared/hemicube_gpu.h"
#include "shared/hemicube_specular_gpu.h"

namespace luz {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Each patch's view of the surfaces for the sky (sky_light.h): its row sum and the cells that saw
// the back of a one-sided surface, which hides the sky as the CPU hemicube's surfaceView counts it,
// and with mirrors and glass what they absorbed (HemicubeGpu::specularView).
std::vector<double> withBackFaces(std::vector<double> sums, const HemicubeGpu& hemicube) {
    const std::span<const double> back = hemicube.backFaceView(), specular = hemicube.specularView();
    for (size_t i = 0; i < sums.size() && i < back.size(); ++i) sums[i] += back[i];
    for (size_t i = 0; i < sums.size() && i < specular.size(); ++i) sums[i] += specular[i];
    return sums;
}

// The sky each row saw through mirrors and glass (empty without them).
std::vector<double> specularSky(const HemicubeGpu& hemicube) {
    const std::span<const double> sky = hemicube.specularSky();
    return {sky.begin(), sky.end()};
}

}  // namespace

uint64_t shooterCacheBytes(const RadiositySettings& settings) {
    return std::max(settings.matrixBudgetBytes, kShooterCacheBytes);
}

bool radiosityOnDevice(const Scene& scene, const RadiositySettings& settings, std::string* why) {
    if (settings.specular.maxDepth == 0 || !sceneHasSpecular(scene)) return true;
    std::string reason;
    if (settings.hemicubeRaster != HemicubeRaster::compute) reason = "with --hemicube-raster raster";
    else if (std::string limit; !deviceSpecularSupports(scene, settings.specular, &limit)) reason = "here: " + limit;
    if (reason.empty()) return true;
    if (why)
        *why = std::string("light through mirrors and glass (extended form factors) has no device path ") + reason +
               "; the radiosity is solved by the CPU hemicubes (--max-depth 0: specular surfaces absorb, on "
               "the device too)";
    return false;
}

GpuRadiositySolution solveRadiosityGpu(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                       const RadiositySettings& settings, bool float64) {
    std::string why;
    if (!radiosityOnDevice(scene, settings, &why)) throw Error(scene.source.string() + ": " + why);
    GpuRadiositySolution out;
    if (settings.useElements()) {
        if (settings.solver != Solver::progressive) {
            // Jacobi, Gauss-Seidel, direct over elements: hemicubes at the patches over the elements on
            // the device (their receiver factors on the CPU, element_rows_gpu.h); the Jacobi sweeps on
            // the device (element_jacobi_gpu.h); Gauss-Seidel, direct and the splits on the CPU (the
            // stats say so).
            HemicubeSettings hemicubeSettings;
            hemicubeSettings.resolution = settings.hemicube;
            hemicubeSettings.raster = settings.hemicubeRaster;
            // Mirrors and glass: the hemicubes continue their specular cells on the device, over
            // each element mesh (the CPU rows' own paths, solveElementsCpu).
            const auto rows = gpuElementRows(context, mesh, hemicubeSettings, elementRowSegmentTest(scene, settings),
                                             elementSpecularPaths(scene, settings));
            // The element sweeps on the device, each channel's block where mirrors and glass tint.
            const bool jacobi = settings.solver == Solver::jacobi;
            GpuSolveOptions gpu;
            gpu.float64 = float64;
            out.solution = solveElements(scene, mesh, settings, *rows,
                                         jacobi ? gpuElementJacobi(context, gpu) : ElementGatherFn{});
            out.solveDevice = jacobi ? "gpu" : "cpu";
            return out;
        }
        // Patches and elements: the shots on the device (hemicubes over the elements, receiver
        // factors, element and patch updates), the subdivision passes on the CPU between them.
        RadiositySolution& s = out.solution;
        HemicubeSettings hemicubeSettings;
        hemicubeSettings.resolution = settings.hemicube;
        hemicubeSettings.raster = settings.hemicubeRaster;
        const ElementProblemFn problemFor =
            elementProblemFn(scene, mesh, settings, &s.directLight, &s.sky, &s.bound);
        const ElementOptions options = elementSolveOptions(scene, settings);
        ElementShooterGpuOptions gpu;
        gpu.float64 = float64;
        gpu.cacheBytes = options.cacheBytes;
        ElementGpuTimes times;
        const auto t0 = std::chrono::steady_clock::now();
        // Mirrors and glass: the shots' hemicubes continue their specular cells on the device.
        const bool extended = settings.specular.maxDepth > 0 && sceneHasSpecular(scene);
        auto elements = std::make_shared<ElementSolution>(
            solveElementsGpu(context, mesh, hemicubeSettings, problemFor, settings.solve, options, gpu, &times,
                             extended ? elementSpecularPaths(scene, settings) : SpecularPathsFn{}));
        // Shots interleave hemicubes and distribution in one submission: both are form factors here.
        s.formFactorSeconds = times.shootSeconds + times.regatherSeconds;
        s.solveSeconds = secondsSince(t0) - s.formFactorSeconds;  // the splits and uploads
        // The cache's bytes per patch and element: rows and coverage, through mirrors and glass
        // their specular parts and the whole factors too (per channel where they tint).
        const uint64_t perEntry = !extended ? 8 : sceneSpecularTints(scene) ? 40 : 16;
        s.matrixBytes = std::min<uint64_t>(options.cacheBytes, uint64_t(mesh.size()) * elements->elements.size() * perEntry);
        s.result = elements->result;
        s.elements = std::move(elements);
        return out;
    }
    RadiositySolution& s = out.solution;
    HemicubeSettings hemicubeSettings;
    hemicubeSettings.resolution = settings.hemicube;
    hemicubeSettings.raster = settings.hemicubeRaster;
    // Mirrors and glass pass light on (extended form factors): the cells that see them continue
    // through a BVH on the device; its build counts in the form factors' time.
    auto t0 = std::chrono::steady_clock::now();
    const auto paths = makeSpecularPaths(scene, mesh, settings.specular);
    const double pathSeconds = secondsSince(t0);
    HemicubeGpu hemicube(context, mesh, hemicubeSettings, paths);
    // After the rows: how many rays their specular cells cast (one readback), and the memory.
    const auto logRays = [&] {
        if (paths)
            log::info(strf("extended form factors (GPU): %llu rays through mirrors and glass, %.1f MiB on the device",
                           (unsigned long long)hemicube.specularRays(), double(hemicube.specularBytes()) / (1 << 20)));
    };
    const uint32_t n = uint32_t(mesh.size());

    if (settings.solver == Solver::progressive) {
        // One hemicube per shot, O(N) memory, everything on the device.
        const auto start = std::chrono::steady_clock::now();
        double gpuSeconds = 0.0;
        ProgressiveGpuOptions gpu;
        gpu.gpuSeconds = &gpuSeconds;
        gpu.shotBalance = &s.shotBalance;
        gpu.float64 = float64;
        // The device's row cache and shooter factors take the memory budget (at least the default).
        const uint64_t cacheBytes = shooterCacheBytes(settings);
        gpu.factorBytes = cacheBytes;
        const RowSource rows = hemicube.shooterRowSource(cacheBytes);
        // Where every row fits the device cache, the hemicubes of all patches that can shoot are
        // made first, batched: the shots then draw nothing (on lavapipe an empty hemicube pass
        // cost ~1 ms a shot). A patch can shoot if it emits or reflects (the first shots of lights
        // and sky are reflected light).
        const std::vector<uint8_t> canShoot = RadiosityProblem::fromScene(scene, mesh).canShoot();
        std::vector<uint32_t> able;
        for (uint32_t p = 0; p < n; ++p)
            if (canShoot[p]) able.push_back(p);
        const auto filling = std::chrono::steady_clock::now();
        hemicube.fillShooterCache(able);
        log::info(strf("progressive (GPU): %zu shooters' hemicubes into the device cache in %.3f s", able.size(),
                       secondsSince(filling)));
        logRays();
        // Under a sky, each patch's view of the surfaces from its cached row (sky_light.h says why).
        std::vector<double> view;
        if (settings.sky.radiance > 0.0 && hemicube.cachedRows()) view = withBackFaces(hemicube.cachedRowSums(), hemicube);
        // Punctual lights change the problem (a first shot), not the solvers: the same E on both devices.
        const RadiosityProblem problem =
            radiosityProblem(scene, mesh, directLightOptions(settings), &s.directLight, settings.sky, &s.sky, view,
                             view.empty() ? std::vector<double>{} : specularSky(hemicube));
        s.bound = solutionBound(scene, problem, settings);
        s.emission = problem.emission;
        s.mirroredShot = problem.mirroredShot;
        s.result = solveProgressiveGpu(context, mesh, problem, rows, settings.solve, gpu);
        const double total = secondsSince(start);
        // Shots interleave hemicubes and distribution in one submission: the split is not timed.
        s.formFactorSeconds = total;
        s.solveSeconds = 0.0;
        s.matrixBytes = 0;
        return out;
    }

    const uint32_t channels = hemicube.channels();
    const uint64_t bytes = checkMatrixBudget(scene, settings, n, channels);
    t0 = std::chrono::steady_clock::now();
    // (jacobi.comp reads the matrix in place in units of 2^-31: rows that take a coarser unit, where
    // extended rows can pass 2, come to the host as floats like the three-channel ones.)
    if (settings.solver == Solver::jacobi && channels == 1 && hemicube.fixedBits() == shared::kHemicubeFixedBits) {
        // The matrix stays where the hemicubes made it: only its row sums come to the host (the
        // sky's view, the stop test's bound), and the sweeps read it in place.
        std::vector<double> sums;
        const vk::Buffer F = hemicube.formFactorMatrixOnDevice(&sums);
        s.formFactorSeconds = pathSeconds + secondsSince(t0);
        logRays();
        s.matrixBytes = bytes;
        const RadiosityProblem problem = radiosityProblem(scene, mesh, directLightOptions(settings), &s.directLight,
                                                          settings.sky, &s.sky, withBackFaces(sums, hemicube),
                                                          specularSky(hemicube));
        s.bound = solutionBound(scene, problem, settings);
        s.emission = problem.emission;  // --direct pixel takes the first shots out of it
        s.mirroredShot = problem.mirroredShot;
        t0 = std::chrono::steady_clock::now();
        GpuSolveOptions gpu;
        gpu.float64 = float64;
        s.result = solveJacobiGpu(context, F, sums, problem, settings.solve, gpu);
        s.solveSeconds = secondsSince(t0);
        return out;
    }
    // Tinting mirrors or glass: three channels of rows (FormFactorMatrix::channels), made on the
    // host from the device's rows and swept on the device (or solved on the CPU: Gauss-Seidel, direct);
    // so too one channel in a coarser fixed point, and the matrix of Gauss-Seidel and direct.
    FormFactorMatrix F;
    F.n = n;
    F.channels = channels;
    F.values = hemicube.formFactorMatrix(channels);
    s.formFactorSeconds = pathSeconds + secondsSince(t0);
    logRays();
    s.matrixBytes = bytes;
    // The view of the surfaces is one number a row: the luminance of the channels' sums (the
    // hemicube's cells are one visibility; the paths' tint weighs their deposits).
    std::vector<double> sums = rowSums(std::span<const float>(F.values).first(size_t(n) * n), n);
    if (channels == 3) {
        const std::vector<double> green = rowSums(std::span<const float>(F.values).subspan(size_t(n) * n, size_t(n) * n), n),
                                  blue = rowSums(std::span<const float>(F.values).subspan(2 * size_t(n) * n), n);
        for (uint32_t i = 0; i < n; ++i) sums[i] = luminance(glm::dvec3(sums[i], green[i], blue[i]));
    }
    const RadiosityProblem problem = radiosityProblem(scene, mesh, directLightOptions(settings), &s.directLight, settings.sky,
                                                      &s.sky, withBackFaces(std::move(sums), hemicube),
                                                      specularSky(hemicube));
    s.bound = solutionBound(scene, problem, settings);
    s.emission = problem.emission;
    s.mirroredShot = problem.mirroredShot;
    t0 = std::chrono::steady_clock::now();
    switch (settings.solver) {
        case Solver::gaussSeidel:
            s.result = solveGaussSeidel(F, problem, settings.solve);
            out.solveDevice = "cpu";
            break;
        case Solver::direct:
            s.result = solveDirect(F, problem);
            out.solveDevice = "cpu";
            break;
        case Solver::jacobi: {  // three channels
            GpuSolveOptions gpu;
            gpu.float64 = float64;
            s.result = solveJacobiGpu(context, F, problem, settings.solve, gpu);
            break;
        }
        case Solver::progressive: break;
    }
    s.solveSeconds = secondsSince(t0);
    return out;
}

}  // namespace luz
