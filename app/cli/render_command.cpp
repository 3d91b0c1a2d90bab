// `luz render`: load, mesh, form factors, solve, Gouraud raster, EXR + PNG, stats.
#include <algorithm>
#include <chrono>
#include <optional>
#include <sys/resource.h>
#include <unistd.h>

#include "cli/camera_choice.h"
#include "cli/commands.h"
#include "cli/emission_scale.h"
#include "cli/scene_camera.h"
#include "cli/stage_plan.h"
#include "cli/stats.h"
#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "raytrace/light/specular/mirror_lights.h"
#include "raytrace/whitted_gpu.h"
#include "render/antialiased_image.h"
#include "render/solution_image.h"
#include "render/output/atomic_file.h"
#include "render/camera_math.h"
#include "render/output/exr_io.h"
#include "render/output/image_fit.h"
#include "render/output/png_io.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

uint64_t defaultMemoryBudget() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) / 4 : (uint64_t(1) << 30);
}

}  // namespace

int runRender(const RenderOptions& optionsIn) {
    RenderOptions options = optionsIn;
    applyQualityPreset(options);
    const auto start = Clock::now();
    RunStats stats;
    stats.scene = options.scene.string();
    stats.hemicube = options.hemicube;
    stats.solver = solverName(options.solver);
    stats.precision = options.precision == Precision::f64 ? "double" : "float";

    // Fail on an unusable destination before any work starts.
    if (options.outputDefaulted) std::filesystem::create_directories(options.output.parent_path());
    const auto pngPath = std::filesystem::path(options.output).replace_extension(".png");
    checkWritableDestination(options.output);
    checkWritableDestination(pngPath);  // the PNG beside it too: a directory there failed after the solve
    if (!options.stats.empty()) checkWritableDestination(options.stats);

    auto t0 = Clock::now();
    Scene scene = loadScene(options.scene, {}, options.sceneIndex);
    // After the load: a scene that is not a scene (a PNG given as the scene, beside which the
    // default -o would write) is named as such first; nothing has been written either way.
    checkDistinctFiles({{"the scene", options.scene}, {"-o", options.output}, {"the PNG beside -o", pngPath},
                        {"--stats", options.stats}});
    scaleEmission(scene, emissionScalePerMaterial(scene, options.emissionScale));  // luz view's light sliders
    stats.seconds["load"] = since(t0);
    stats.triangles = scene.triangleCount();
    stats.sceneIndex = scene.sceneIndex;
    const Camera camera = chooseCamera(scene, options);
    const uint32_t width = options.width, height = imageHeight(camera, options.width, options.height);
    stats.width = width, stats.height = height;
    log::info(strf("%s: %zu triangles, %zu materials, %zu cameras, %zu lights", scene.source.string().c_str(),
                   scene.triangleCount(), scene.materials.size(), scene.cameras.size(), scene.lights.size()));
    const bool anySpecular =
        std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) { return m.specular(); });
    // --reflections auto: the ray pass runs only where a material has k_r or k_t above zero.
    // --direct pixel: every visible point gets its direct light in the ray pass, which then always runs.
    const bool directPixel = options.direct == DirectMode::pixel;
    const bool rayPass = directPixel || options.reflections == Reflections::on ||
                         (options.reflections == Reflections::automatic && anySpecular);
    if (rayPass && options.device == Device::gpu && options.maxDepth > gpuTracerMaxDepth())
        throw UsageError(strf("--max-depth %u: the GPU ray pass supports at most %u (its stack is fixed); use "
                              "--device cpu for deeper trees",
                              options.maxDepth, gpuTracerMaxDepth()));

    // The Vulkan device: the raster pass always runs there, the other stages where the plan puts
    // them (cli/stage_plan.h). Made before meshing, so that an image the device cannot hold is
    // refused before any work.
    t0 = Clock::now();
    vk::ContextOptions contextOptions = vk::ContextOptions::fromEnvironment();
    contextOptions.validation = contextOptions.validation || options.validation;
    if (!options.vkDevice.empty()) contextOptions.device = options.vkDevice;
    vk::Context context(contextOptions);
    stats.device = context.report().name;
    const double contextSeconds = since(t0);
    checkImageFits(context, width, height);
    const StagePlan plan = planStages(options.device, context.report(), rayPass ? options.maxDepth : 0, gpuTracerMaxDepth());
    if (options.device == Device::automatic)
        for (const std::string& line : plan.why) log::info("--device auto: " + line);

    t0 = Clock::now();
    MeshingOptions meshing;
    meshing.patchSize = options.patchSize;
    meshing.maxPatches = options.maxPatches;
    meshing.resolveContacts = options.contacts;
    const PatchMesh mesh = meshScene(scene, meshing);
    stats.seconds["mesh"] = since(t0);
    stats.patches = mesh.size();
    stats.groupedPatches = mesh.groupedPatches;
    stats.degenerateTriangles = mesh.degenerateTrianglesDropped;
    stats.patchesCut = mesh.contacts.patchesCut;
    stats.patchesHidden = mesh.contacts.hiddenCulled;
    fitHemicubeToMesh(options, mesh.size());
    stats.hemicube = options.hemicube;
    log::info(strf("%zu patches (%zu degenerate triangles dropped; %zu cut along contacts, %zu hidden culled), "
                   "hemicube %u", mesh.size(), mesh.degenerateTrianglesDropped, mesh.contacts.patchesCut,
                   mesh.contacts.hiddenCulled, options.hemicube));
    if (mesh.groupedPatches > 0)
        log::info(strf("%zu of the patches group small triangles (%zu polygons in all) into patches of about the "
                       "patch size", mesh.groupedPatches, mesh.groupedPolygons));
    if (mesh.clustering.clusters > 0)
        log::info(strf("more separate surfaces than the budget: %zu patches clustered across surfaces into %zu "
                       "(radiosity/mesh/clustering.h)", mesh.clustering.patchesBefore, mesh.size()));
    if (!(options.patchSize > 0.0f) && mesh.size() > size_t(options.maxPatches) * 11 / 10)
        log::warn(strf("%zu patches for a budget of %u: the scene has more separate surfaces than the budget and "
                       "clustering could not merge them further (patches of one material, facing within 30 degrees "
                       "of each other, nearby); raise --max-patches or expect a slower solve", mesh.size(),
                       options.maxPatches));
    // A scene with no emitter and no punctual light is lit by a uniform sky (--sky L, default 1).
    const bool unlit = skyRadianceFor(scene, 1.0) > 0.0;
    const double sky = skyRadianceFor(scene, options.sky);
    if (unlit && sky > 0.0)
        log::info(strf("%s: no emissive material and no punctual light: added a uniform sky of radiance %g "
                       "(--sky L sets it, --sky 0 turns it off)", scene.source.string().c_str(), sky));
    else if (unlit)
        log::warn(scene.source.string() + ": no emissive material, no punctual light and --sky 0: the image will be black");


    RadiositySettings settings;
    settings.solver = options.solver;
    settings.hemicube = options.hemicube;
    settings.hemicubeRaster = options.hemicubeRaster;
    settings.solve.tolerance = options.tolerance;
    settings.solve.maxIterations = options.maxIterations;
    settings.matrixBudgetBytes = options.memoryBudget ? options.memoryBudget : defaultMemoryBudget();
    settings.sky.radiance = sky;
    settings.elements.subdivision.threshold = options.subdivideThreshold;
    settings.elements.subdivision.minElementSize = options.minElementSize;
    settings.specular = {options.maxDepth, options.minWeight};
    settings.directLight.caustics.raysPerPatch = options.causticRays;
    // Extended form factors (light through mirrors and glass, radiosity/form_factors/specular_paths.h):
    // where the device has no pass for them (radiosityOnDevice says which), the radiosity stage runs
    // on the CPU, said in the log; the device's rows would be the old ones, with specular surfaces
    // absorbing.
    Device radiosityDevice = plan.radiosity;
    RadiositySettings deviceSettings = settings;
    if (options.memoryBudget == 0)  // on the device, a quarter of its memory, as the budget is stated
        deviceSettings.matrixBudgetBytes = std::max<uint64_t>(context.report().deviceLocalBytes / 4, 1);
    std::string why;
    if (radiosityDevice == Device::gpu && !radiosityOnDevice(scene, deviceSettings, &why)) {
        radiosityDevice = Device::cpu;
        why = scene.source.string() + ": " + why;
        if (options.device == Device::gpu) log::warn(why);
        else log::info(why);
    }
    RadiositySolution solution;
    if (radiosityDevice == Device::gpu) {
        settings = deviceSettings;
        const GpuRadiositySolution gpu =
            solveRadiosityGpu(context, scene, mesh, settings, options.precision == Precision::f64);
        solution = gpu.solution;
        stats.formFactorDevice = std::string(gpu.formFactorDevice) == "gpu" ? context.report().name : "cpu";
        stats.solveDevice = std::string(gpu.solveDevice) == "gpu" ? context.report().name : "cpu";
        if (solution.elements)
            log::info(options.solver == Solver::progressive
                          ? "patches and elements: hemicubes and shots on the device, subdivision passes on the CPU"
                      : options.solver == Solver::jacobi
                          ? "patches and elements: hemicubes and Jacobi sweeps on the device; receiver factors, the "
                            "matrix's transposition and subdivision on the CPU"
                          : strf("patches and elements: hemicubes on the device; receiver factors, the %s solve and "
                                 "subdivision on the CPU", solverName(options.solver)));
    } else {
        solution = solveRadiosityCpu(scene, mesh, settings);
        stats.formFactorDevice = stats.solveDevice = "cpu";
    }
    if (solution.sky.added) {
        stats.sky = solution.sky.radiance;
        stats.skyFraction = solution.sky.visibleFraction;
        log::info(strf("sky: %llu visibility rays, %.3g of the surface area sees the sky (area-weighted), %.3f s",
                       (unsigned long long)solution.sky.rays, solution.sky.visibleFraction, solution.sky.seconds));
        if (!(solution.sky.visibleFraction > 1e-4))
            log::warn(scene.source.string() + ": no emissive material, no punctual light, and (almost) no surface sees the "
                                              "sky (a closed scene): the image will be black");
    }
    uint64_t shadowTests = 0;
    if (!scene.lights.empty()) {
        const DirectLightStats& d = solution.directLight;
        stats.lights = d.lights;
        stats.shadowRays = d.shadow.shadowRays;
        stats.causticRays = d.caustics.rays;
        shadowTests = d.shadow.triangleTests;
        stats.seconds["direct_light"] = d.seconds;
        log::info(strf("%zu punctual light(s) as a first shot: %llu shadow rays, %.2f triangle tests per shadow ray "
                       "(light buffers: %llu entries), %.3f s",
                       d.lights, (unsigned long long)d.shadow.shadowRays, d.shadow.testsPerShadowRay(),
                       (unsigned long long)d.lightBufferEntries, d.seconds));
        if (d.mirrorPlanes > 0 && d.mirrorBounces > 0)
            log::info(strf("punctual light(s) mirrored in %zu planar mirror(s) as part of the first shot (up to %u "
                           "reflection(s))",
                           d.mirrorPlanes, d.mirrorBounces));
        if (d.caustics.rays > 0)
            log::info(strf("punctual light(s) through glass and curved mirrors: %llu light rays towards %.1f %% of the "
                           "directions, %llu landings on patches, %.3f s (--caustic-rays)",
                           (unsigned long long)d.caustics.rays, 100.0 * d.caustics.markedFraction,
                           (unsigned long long)d.caustics.landings, d.caustics.seconds));
        if (d.mirrorImagesLeftOut)
            log::warn(strf("%s: %zu planar mirror planes, more than %zu: the punctual lights' light reflected by them is "
                           "%s",
                           scene.source.string().c_str(), d.mirrorPlanes, MirrorLights::kMaxImageChains,
                           d.caustics.rays > 0 ? "traced by the first shot's light rays instead (--caustic-rays)"
                                               : "left out of the radiosity's first shot (it still reaches the patches "
                                                 "after a diffuse bounce; --caustic-rays traces it)"));
    }
    stats.direct = directPixel ? "pixel" : "patch";
    stats.seconds["form_factors"] = solution.formFactorSeconds;
    stats.seconds["solve"] = solution.solveSeconds;
    stats.formFactorBytes = solution.matrixBytes;
    stats.receiversAboveHemisphere = solution.shotBalance.receiversAbove;
    stats.largestReceiverSum = solution.shotBalance.largestColumn;
    if (solution.shotBalance.receiversAbove)
        log::info(strf("%u receivers' factors summed above their hemisphere (at most %.3f): scaled to 1 in %u passes, "
                       "the shots keep %.4f of what they delivered (radiosity/solve/shooting/shot_balance.h)",
                       solution.shotBalance.receiversAbove, solution.shotBalance.largestColumn,
                       solution.shotBalance.passes, solution.shotBalance.delivered));
    stats.iterations = solution.result.iterations;
    if (solution.result.residual >= 0.0) stats.residual = solution.result.residual;
    if (solution.result.unshotFraction >= 0.0) stats.unshotFraction = solution.result.unshotFraction;
    stats.converged = solution.result.converged;
    if (solution.result.converged) log::info(solution.result.message);
    else log::warn(solution.result.message);
    // Physics bounds the answer whatever the scene: a value outside them is a bug, and nothing is
    // written (radiosity/solve/physical_bounds.h).
    const std::string solverLabel = strf("%s solve on the %s", solverName(options.solver),
                                         stats.solveDevice == "cpu" ? "CPU" : "device");
    checkPhysicalBounds(solution.result.radiosity, solution.bound, solution.result.errorBound, scene.source.string(),
                        solverLabel, "patch");
    if (solution.elements)
        checkPhysicalBounds(solution.elements->elementRadiosity, solution.bound, solution.result.errorBound,
                            scene.source.string(), solverLabel, "element");

    if (solution.elements) {
        const ElementSolution& e = *solution.elements;
        stats.elements = e.elements.size();
        stats.subdivisionPasses = e.passes;
        log::info(strf("%zu elements on %zu patches after %u subdivision pass(es) (%zu elements split, %llu hemicubes, "
                       "%llu of them re-gathering)", e.elements.size(), mesh.size(), e.passes, e.elementsSplit,
                       (unsigned long long)e.rowsMade, (unsigned long long)e.regatherRows));
    }

    // The view-dependent passes (render/solution_image.h): the Gouraud raster pass and the ray pass
    // at each subpixel sample, the ray pass on the device where the plan puts it, else its CPU twin.
    SolutionImageOptions imageOptions;
    imageOptions.directPixel = directPixel;
    imageOptions.rayPass = rayPass;
    imageOptions.rayPassOnDevice = plan.reflections == Device::gpu;
    imageOptions.spp = options.spp;
    imageOptions.refine = {options.refineSpp.value_or(0), options.refineContrast};
    imageOptions.lightSamples = options.lightSamples;
    imageOptions.maxDepth = options.maxDepth;
    imageOptions.minWeight = options.minWeight;
    imageOptions.accel = options.accel;
    imageOptions.sky = sky;
    imageOptions.hemicube = options.hemicube;
    const SolutionImage solved = renderSolutionImage(context, scene, mesh, solution, camera, width, height, imageOptions);
    const AntialiasedImage& drawn = solved.drawn;
    if (directPixel) stats.seconds["indirect"] = solved.indirectSeconds;
    stats.spp = options.spp;
    stats.lightSamples = directPixel ? solved.trace.lightSamples * options.spp : 0;
    ImageRGB image = drawn.image;
    if (drawn.gpuRasterSeconds >= 0.0) stats.gpuRasterSeconds = drawn.gpuRasterSeconds;
    stats.seconds["render"] = solved.rasterSetupSeconds + drawn.rasterSeconds + contextSeconds;
    stats.seconds["antialiasing"] = drawn.extraSeconds;
    if (options.spp > 1)
        log::info(strf("--spp %u: the raster and ray passes at %u points of each pixel (box filter); samples 2..%u "
                       "took %.3f s", options.spp, options.spp, options.spp, drawn.extraSeconds));
    // What refined: --direct pixel with two or more samples only (render/antialiased_image.h).
    stats.refineSpp = directPixel && options.spp >= 2 && rayPass ? imageOptions.refine.samples : 0;
    stats.refinedPixels = drawn.refined.pixels;
    stats.refinePrimaryRays = drawn.refined.primaryRays;
    if (drawn.refined.pixels > 0) {
        stats.seconds["refine"] = drawn.refined.seconds;
        log::info(strf("--refine-spp %u: %zu pixels (%.1f %%) whose samples differ by more than %g sampled again "
                       "(%.3f s)", imageOptions.refine.samples, drawn.refined.pixels,
                       100.0 * double(drawn.refined.pixels) / (double(width) * height), imageOptions.refine.contrast,
                       drawn.refined.seconds));
    }

    if (rayPass) {
        const TraceOptions& trace = solved.trace;
        const bool onGpu = imageOptions.rayPassOnDevice;
        const ReflectionPassStats& pass = drawn.rays;
        stats.seconds["reflections"] = pass.seconds;
        stats.reflectionPixels = pass.specularPixels;
        stats.reflectionDevice = onGpu ? context.report().name : "cpu";
        stats.accel = accelName(trace.accel);
        stats.rays = pass.trace.rays;
        stats.shadowRays += pass.trace.shadowRays + pass.trace.directShadowRays;
        stats.directShadowRays = pass.trace.directShadowRays;
        shadowTests += pass.trace.shadowTriangleTests + pass.trace.directShadowTests;
        if (directPixel)
            log::info(strf("--direct pixel: %llu shading points, %llu shadow and sky rays (%u per emitter), %.2f "
                           "triangle tests per ray", (unsigned long long)pass.trace.directPoints,
                           (unsigned long long)pass.trace.directShadowRays, trace.lightSamples,
                           pass.trace.directShadowRays ? double(pass.trace.directShadowTests) /
                                                             double(pass.trace.directShadowRays) : 0.0));
        if (pass.trace.shadowRays > 0)
            log::info(strf("ray pass: %llu highlight shadow rays, %.2f triangle tests per shadow ray, %llu highlights",
                           (unsigned long long)pass.trace.shadowRays, pass.trace.testsPerShadowRay(),
                           (unsigned long long)pass.trace.highlights));
        stats.primaryRays = pass.trace.primaryRays;
        stats.reflectionRays = pass.trace.reflectionRays;
        stats.transmissionRays = pass.trace.transmissionRays;
        stats.boxTestsPerRay = pass.trace.boxTestsPerRay();
        stats.triangleTestsPerRay = pass.trace.triangleTestsPerRay();
        stats.cellVisitsPerRay = pass.trace.cellVisitsPerRay();
        stats.raysPerSecond = pass.trace.raysPerSecond();
        log::info(strf("ray pass (%s, %s): %zu pixels traced, %zu of them specular, %llu rays, %.1f box and %.1f "
                       "triangle tests per ray",
                       stats.reflectionDevice.c_str(), stats.accel.c_str(), pass.tracedPixels, pass.specularPixels,
                       (unsigned long long)pass.trace.rays, pass.trace.boxTestsPerRay(),
                       pass.trace.triangleTestsPerRay()));
    } else {
        stats.seconds["reflections"] = 0.0;  // nothing specular: the pass costs nothing
    }
    if (stats.shadowRays > 0) stats.shadowTestsPerRay = double(shadowTests) / double(stats.shadowRays);
    stats.peakDeviceBytes = context.peakDeviceBytes();
    stats.validation = context.validationEnabled();
    stats.validationErrors = context.validationErrors();
    if (context.validationErrors() > 0)
        throw Error(strf("%u Vulkan validation error(s) (printed above); no output written", context.validationErrors()));

    const float exposure = options.exposure > 0.0f ? options.exposure : autoExposure(image);
    writePng(pngPath, image.width, image.height, toneMapSrgb8(image, exposure));
    writeExr(options.output, image);
    stats.seconds["total"] = since(start);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    stats.peakHostBytes = uint64_t(usage.ru_maxrss) * 1024;
    if (!options.stats.empty()) writeStats(options.stats, stats);
    log::info(strf("wrote %s and %s (%.2f s)", options.output.string().c_str(), pngPath.string().c_str(),
                   *stats.seconds["total"]));
    return kExitOk;
}

}  // namespace luz
