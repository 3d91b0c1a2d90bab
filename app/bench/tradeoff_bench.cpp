// The trade study: configurations of the radiosity pipeline timed and measured against a cached
// path-traced reference, Pareto front marked (a row is on it when no other row of its scene is
// both faster and more accurate).
#include "bench/tradeoff_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

#include "cli/options.h"
#include "cli/scene_camera.h"
#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "metrics/image_error.h"
#include "metrics/patch_error.h"
#include "pathtrace/path_tracer.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "render/output/atomic_file.h"
#include "render/output/exr_io.h"
#include "render/output/png_io.h"
#include "render/output/tonemap.h"
#include "render/solution_image.h"
#include "raytrace/light/sky_light.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds of the whole process (every thread: TBB workers, lavapipe's): on a machine shared
// with other work, CPU time measures what a configuration costs where wall time mostly measures the
// neighbours. On an idle machine wall time is about CPU time over the parallelism reached.
double processCpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Config {
    std::string group;  // grid | adaptive | solver | tolerance | precision | direct
    uint32_t maxPatches = 2000;
    uint32_t hemicube = 128;
    Solver solver = Solver::progressive;
    double tolerance = 1e-3;
    bool gpu = false;
    bool f64 = false;
    std::string preset;  // draft | default | high where the row is that preset
    double threshold = 0.0;  // --subdivide-threshold (group adaptive): patches and elements
    // The image (render/solution_image.h): --direct patch (the radiosity's own image: every group
    // but direct) or pixel (group direct: luz render's default), its light samples per pixel and
    // subpixel samples.
    bool directPixel = false;
    uint32_t lightSamples = TraceOptions::kDefaultLightSamples;
    uint32_t spp = 1;
    uint32_t refine = 0;  // --refine-spp (render/adaptive_samples.h); 0: none
};

struct Row {
    std::string scene;
    Config config;
    size_t patches = 0;
    size_t elements = 0;  // receivers: the patches, or the adaptive elements
    uint32_t iterations = 0;
    bool converged = false;
    double seconds = 0.0, formFactorSeconds = 0.0, solveSeconds = 0.0, imageSeconds = 0.0;
    double cpuSeconds = 0.0;  // the cost axis of the study (see processCpuSeconds)
    uint32_t runs = 0;
    ImageError error;
    double patchErrorMax = -1.0;  // against Gaussian elimination on the same patches and hemicube
    bool pareto = false;
};

struct Measured {
    ImageRGB image;
    PatchMesh mesh;
    RadiositySolution solution;
    double seconds = 0.0, imageSeconds = 0.0, cpuSeconds = 0.0;
};

std::filesystem::path defaultCacheDir() {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return (ec ? std::filesystem::path("build") : exe.parent_path()) / "out" / "reference";
}

// The whole pipeline a `luz render` runs after loading: mesh, form factors, solve, then its
// view-dependent passes (render/solution_image.h: the --direct pixel split, the Gouraud raster, the
// ray pass where something is specular or with --direct pixel, each subpixel sample). The ray pass
// runs on its CPU twin (where luz render's --device auto puts it on lavapipe; on a GPU it would
// take the device's), so rows compare across machines by the same code.
Measured runPipeline(vk::Context& context, const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                     const Config& c) {
    Measured m;
    const auto t0 = Clock::now();
    const double cpu0 = processCpuSeconds();
    MeshingOptions meshing;
    meshing.maxPatches = c.maxPatches;
    m.mesh = meshScene(scene, meshing);
    const RenderOptions defaults;
    RadiositySettings s;
    s.solver = c.solver;
    s.hemicube = c.hemicube;
    s.solve.tolerance = c.tolerance;
    s.matrixBudgetBytes = uint64_t(2) << 30;
    s.elements.subdivision.threshold = c.threshold;
    s.sky.radiance = skyRadianceFor(scene, defaults.sky);  // as luz render: only scenes with no light
    m.solution = c.gpu ? solveRadiosityGpu(context, scene, m.mesh, s, c.f64).solution : solveRadiosityCpu(scene, m.mesh, s);
    const auto t1 = Clock::now();
    SolutionImageOptions image;
    image.directPixel = c.directPixel;
    image.rayPass = c.directPixel ||
                    std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& x) { return x.specular(); });
    image.spp = c.spp;
    image.refine = {c.refine, kDefaultRefineContrast};
    image.lightSamples = c.lightSamples;
    image.sky = s.sky.radiance;
    image.hemicube = c.hemicube;
    m.image = renderSolutionImage(context, scene, m.mesh, m.solution, camera, width, height, image).drawn.image;
    m.imageSeconds = since(t1);
    m.seconds = since(t0);
    m.cpuSeconds = processCpuSeconds() - cpu0;
    return m;
}

struct Reference {
    ImageRGB radiance, standardError;
    uint32_t samples = 0;
    double seconds = 0.0;  // 0 when read from the cache
};

Reference loadOrRenderReference(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                uint32_t samples, const std::filesystem::path& cacheDir) {
    std::filesystem::create_directories(cacheDir);
    // "_area": paths through the whole pixel (a box filter); older caches sampled the pixel centres.
    const std::string stem = strf("%s_%ux%u_%uspp_area", scene.source.stem().c_str(), width, height, samples);
    const auto radiancePath = cacheDir / (stem + ".exr"), errorPath = cacheDir / (stem + ".stderr.exr");
    Reference r;
    r.samples = samples;
    PathTraceOptions options;
    if (std::filesystem::exists(radiancePath) && std::filesystem::exists(errorPath)) {
        r.radiance = readExr(radiancePath);
        r.standardError = readExr(errorPath);
        // The EXR keeps no emitter mask: the camera rays alone find it again.
        r.radiance.emitterMask = emitterPixels(scene, camera, width, height);
        log::info("reference (cached): " + radiancePath.string());
    } else {
        log::info(strf("reference: path tracing %s at %u x %u, %u samples per pixel (cached in %s)",
                       scene.source.filename().c_str(), width, height, samples, cacheDir.c_str()));
        options.samplesPerPixel = samples;
        PathTraceImage image = PathTracer(scene, options).render(camera, width, height);
        r.seconds = image.seconds;
        writeExr(errorPath, image.standardError);
        writeExr(radiancePath, image.radiance);
        r.radiance = std::move(image.radiance);
        r.standardError = std::move(image.standardError);
        // The same mask as a cached reference gets (the path tracer's own, of every path's first
        // hit and not grown, scored the first run differently from every later one).
        r.radiance.emitterMask = emitterPixels(scene, camera, width, height);
    }
    if (r.radiance.width != width || r.radiance.height != height)
        throw Error(radiancePath.string() + ": cached reference has the wrong size; delete it");
    return r;
}

std::vector<Config> sweep(bool quick, bool gpu) {
    std::vector<Config> out;
    auto add = [&](const std::string& group, uint32_t patches, uint32_t hemicube, Solver solver, double tolerance,
                   bool onGpu = false, bool f64 = false) {
        Config c;
        c.group = group, c.maxPatches = patches, c.hemicube = hemicube, c.solver = solver, c.tolerance = tolerance;
        c.gpu = onGpu, c.f64 = f64;
        out.push_back(c);
    };
    // The rows with luz render's --direct pixel image: light samples per pixel and subpixel samples.
    // The presets' rows (as applyQualityPreset sets them, solver, light samples and spp default).
    auto direct = [&](uint32_t patches, uint32_t hemicube, uint32_t lightSamples, uint32_t spp, uint32_t refine = 0) {
        Config c;
        c.group = "direct", c.maxPatches = patches, c.hemicube = hemicube;
        c.directPixel = true, c.lightSamples = lightSamples, c.spp = spp, c.refine = refine;
        for (auto [q, name] : {std::pair{Quality::draft, "draft"}, {Quality::standard, "default"}, {Quality::high, "high"}}) {
            RenderOptions r;
            r.quality = q;
            applyQualityPreset(r);
            if (r.maxPatches == patches && r.hemicube == hemicube && r.lightSamples == lightSamples && r.spp == spp &&
                r.refineSpp.value_or(0) == refine)
                c.preset = name;
        }
        out.push_back(c);
    };
    auto adaptive = [&](uint32_t patches, uint32_t hemicube, double threshold, Solver solver = Solver::progressive) {
        add("adaptive", patches, hemicube, solver, 1e-3);
        out.back().threshold = threshold;
    };
    if (quick) {
        for (uint32_t p : {60u, 240u})
            for (uint32_t h : {16u, 32u}) add("grid", p, h, Solver::progressive, 1e-3);
        adaptive(60, 16, 0.1);
        add("solver", 240, 32, Solver::jacobi, 1e-3);
        add("tolerance", 240, 32, Solver::progressive, 1e-1);
        if (gpu) add("precision", 60, 16, Solver::jacobi, 1e-3, true, false);
        direct(60, 16, 4, 1);
        direct(60, 16, 4, 2);
        direct(60, 16, 4, 2, 8);
        return out;
    }
    // Patch count x hemicube resolution, progressive refinement on the CPU (luz render's default
    // solver; --device cpu is the fast path on a CPU Vulkan driver). Left out, to keep the sweep
    // within tens of minutes on a shared 2-core machine: hemicube 512 above 500 patches (at 2000
    // patches it measured the same error as 256 for 4x the time) and 8000 x 32 (a hemicube cell
    // larger than most patches: error 0.46, off the front).
    for (uint32_t p : {125u, 500u, 2000u, 8000u})
        for (uint32_t h : {32u, 64u, 128u, 256u, 512u})
            if (!(h == 512 && p > 500) && !(p == 8000 && h == 32)) add("grid", p, h, Solver::progressive, 1e-3);
    // Patches and elements with adaptive subdivision (docs/elements.md): coarse patches, elements
    // split where B varies by more than the threshold (times the brightest non-emitter's B).
    // Coarser hemicubes than the grid's are swept too: the main shooters' light on split elements
    // is re-gathered by rays (ray_factors.h), so the hemicube matters less there.
    for (uint32_t p : {125u, 500u, 1000u})
        for (uint32_t h : {32u, 64u})
            for (double t : {0.0125, 0.025, 0.05, 0.1}) adaptive(p, h, t);
    adaptive(2000, 128, 0.05);
    // The gathering form (a patches x elements matrix, element_gathering.h) on the same meshes.
    for (uint32_t p : {125u, 500u}) adaptive(p, 64, 0.05, Solver::jacobi);
    // Solvers: the matrix solvers along the grid's diagonal (the full matrix, rows in parallel).
    for (auto [p, h] : {std::pair{125u, 32u}, {500u, 64u}, {2000u, 128u}, {8000u, 256u}}) add("solver", p, h, Solver::jacobi, 1e-3);
    add("solver", 2000, 128, Solver::gaussSeidel, 1e-3);
    add("solver", 500, 64, Solver::direct, 1e-3);
    add("solver", 2000, 128, Solver::direct, 1e-3);
    // Tolerance at the default mesh and hemicube (1e-3 is in the grid and solver rows).
    for (double t : {1e-1, 1e-2, 1e-4, 1e-5}) {
        add("tolerance", 2000, 128, Solver::progressive, t);
        add("tolerance", 2000, 128, Solver::jacobi, t);
    }
    // --direct pixel (luz render's default image): light samples per pixel at the presets' meshes,
    // then subpixel samples (the pixel's light samples shared out over them) at the default mesh.
    for (auto [p, h] : {std::pair{500u, 64u}, {2000u, 128u}, {8000u, 128u}})
        for (uint32_t l : {1u, 4u, 16u, 64u}) direct(p, h, l, 1);
    for (uint32_t spp : {2u, 4u, 8u}) direct(2000, 128, 16, spp);
    direct(2000, 128, 64, 4);
    direct(500, 64, 16, 4);
    direct(8000, 128, 16, 4);
    direct(8000, 128, 64, 4);
    // Adaptive samples (--refine-spp, the presets' 32 since 2026-12-25): the pixels whose samples
    // disagree, and their neighbours, sampled again at 16 or 32 new points.
    for (uint32_t refine : {16u, 32u}) direct(2000, 128, 16, 4, refine);
    direct(2000, 128, 64, 4, 32);
    direct(500, 64, 16, 4, 32);
    direct(8000, 128, 64, 4, 32);
    direct(8000, 256, 64, 4, 32);  // high since the hemicube is fitted to the mesh (cli/options.h)
    // float vs double: the GPU solvers (lavapipe here); the CPU solvers are double only.
    if (gpu) {
        for (bool f64 : {false, true}) {
            add("precision", 500, 64, Solver::jacobi, 1e-3, true, f64);
            add("precision", 500, 64, Solver::progressive, 1e-3, true, f64);
            add("precision", 2000, 128, Solver::jacobi, 1e-3, true, f64);
        }
    }
    return out;
}

void markPareto(std::vector<Row>& rows, size_t begin) {
    for (size_t i = begin; i < rows.size(); ++i) {
        const double ti = rows[i].cpuSeconds, ei = rows[i].error.relativeNoiseCorrectedRmse;
        bool dominated = false;
        for (size_t j = begin; j < rows.size() && !dominated; ++j) {
            if (j == i) continue;
            const double tj = rows[j].cpuSeconds, ej = rows[j].error.relativeNoiseCorrectedRmse;
            dominated = tj <= ti && ej <= ei && (tj < ti || ej < ei);
        }
        rows[i].pareto = !dominated;
    }
}

// RFC 4180: a field with a comma or a quote is quoted, quotes doubled (device names have commas).
std::string csvField(const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string out = "\"";
    for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

void writeCsv(const std::filesystem::path& path, const std::vector<Row>& rows, const std::string& device) {
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream out(tmp);
        out << "scene,group,preset,device,solver,precision,max_patches,patches,hemicube,tolerance,iterations,converged,"
               "runs,cpu_seconds,seconds,form_factor_seconds,solve_seconds,image_seconds,mre,rel_rmse,rel_rmse_corrected,"
               "ref_noise_rel_rmse,ref_noise_mre,mean_ratio,patch_error_max,pareto,subdivide_threshold,elements,direct,"
               "light_samples,spp,refine_spp\n";
        for (const Row& r : rows) {
            const ImageError& e = r.error;
            out << strf("%s,%s,%s,%s,%s,%s,%u,%zu,%u,%g,%u,%d,%u,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%s,%d,%g,%zu,"
                        "%s,%u,%u,%u\n",
                        r.scene.c_str(), r.config.group.c_str(), r.config.preset.c_str(),
                        csvField(r.config.gpu ? device : "cpu").c_str(), solverName(r.config.solver),
                        !r.config.gpu || r.config.f64 ? "double" : "float",  // the CPU solvers are double
                        r.config.maxPatches, r.patches, r.config.hemicube, r.config.tolerance, r.iterations,
                        r.converged ? 1 : 0, r.runs, r.cpuSeconds, r.seconds, r.formFactorSeconds, r.solveSeconds, r.imageSeconds,
                        e.meanRelativeError, e.relativeRmse, e.relativeNoiseCorrectedRmse,
                        e.referenceMean > 0 ? e.referenceNoiseRmse / e.referenceMean : 0.0, e.referenceNoiseMre, e.meanRatio,
                        r.patchErrorMax >= 0 ? strf("%.3g", r.patchErrorMax).c_str() : "", r.pareto ? 1 : 0,
                        r.config.threshold, r.elements, r.config.directPixel ? "pixel" : "patch",
                        r.config.directPixel ? r.config.lightSamples : 0u, r.config.spp, r.config.refine);
        }
        if (!out) throw std::runtime_error("write failed");
    });
}

}  // namespace

int runTradeoffBench(const TradeoffOptions& optionsIn) {
    TradeoffOptions o = optionsIn;
    if (o.scenes.empty()) {
        o.scenes.push_back(std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf");
        if (!o.quick) o.scenes.push_back(std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "hard_light.gltf");
    }
    if (o.csv.empty()) o.csv = std::filesystem::path("out") / "tradeoff.csv";
    if (o.cacheDir.empty()) o.cacheDir = defaultCacheDir();
    const uint32_t width = o.width ? o.width : (o.quick ? 32 : 128);
    const uint32_t samples = o.referenceSamples ? o.referenceSamples : (o.quick ? 64 : 8192);
    if (o.csv.has_parent_path()) std::filesystem::create_directories(o.csv.parent_path());
    checkWritableDestination(o.csv);

    vk::Context context(vk::ContextOptions::fromEnvironment());
    const std::string device = context.report().name;
    std::vector<Config> configs = sweep(o.quick, o.gpu);
    if (!o.groups.empty())
        std::erase_if(configs, [&](const Config& c) { return std::find(o.groups.begin(), o.groups.end(), c.group) == o.groups.end(); });
    std::vector<Row> rows;
    const auto start = Clock::now();
    std::printf("| scene | group | preset | device | solver | precision | patches | elements | hemicube | tolerance | direct | light "
                "samples | spp | refine | CPU s | wall s | MRE | rel. RMSE (noise-corrected) | reference noise (rel. RMSE) | "
                "mean ratio |\n|---|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& scenePath : o.scenes) {
        const Scene scene = loadScene(scenePath);
        const Camera camera = chooseCamera(scene, "");
        const uint32_t height = imageHeight(camera, width, 0);
        const Reference ref = loadOrRenderReference(scene, camera, width, height, samples, o.cacheDir);
        const size_t first = rows.size();
        // Gaussian elimination on the tolerance rows' patches and hemicube: the per-patch error of
        // an iterative solve against the exact solution of the same discrete system.
        std::vector<glm::dvec3> exactB;
        for (const Config& c : configs) {
            Row row;
            row.scene = scene.source.stem().string();
            row.config = c;
            // Cheap rows are run three times and the median kept; the rest once (a shared 2-core
            // machine: read differences under ~20 % as noise).
            std::vector<double> times, cpuTimes;
            Measured m;
            do {
                m = runPipeline(context, scene, camera, width, height, c);
                times.push_back(m.seconds);
                cpuTimes.push_back(m.cpuSeconds);
            } while (times.size() < 3 && m.cpuSeconds < 1.0);
            std::sort(times.begin(), times.end());
            std::sort(cpuTimes.begin(), cpuTimes.end());
            row.runs = uint32_t(times.size());
            row.seconds = times[times.size() / 2];
            row.cpuSeconds = cpuTimes[cpuTimes.size() / 2];
            row.formFactorSeconds = m.solution.formFactorSeconds;
            row.solveSeconds = m.solution.solveSeconds;
            row.imageSeconds = m.imageSeconds;
            row.patches = m.mesh.size();
            row.elements = m.solution.elements ? m.solution.elements->elements.size() : m.mesh.size();
            row.iterations = m.solution.result.iterations;
            row.converged = m.solution.result.converged;
            row.error = compareImages(m.image, ref.radiance, &ref.standardError);
            if (c.group == "tolerance" || (c.group != "precision" && c.maxPatches == 2000 && c.hemicube == 128 &&
                                           c.solver != Solver::direct)) {
                if (exactB.empty()) {
                    Config d = c;
                    d.solver = Solver::direct;
                    d.gpu = false;
                    d.threshold = 0.0;  // the patches' exact solution (on the patches, not elements)
                    d.directPixel = false, d.spp = 1;  // the solution is what is compared
                    exactB = runPipeline(context, scene, camera, width, height, d).solution.result.radiosity;
                }
                if (exactB.size() == m.solution.result.radiosity.size())
                    row.patchErrorMax = comparePatchRadiosity(m.solution.result.radiosity, exactB, m.mesh).maxAbsoluteError;
            }
            if (!o.dumpDir.empty()) {
                // The row's image and |image - reference| (x4), both at the reference's exposure.
                std::filesystem::create_directories(o.dumpDir);
                const float exposure = autoExposure(ref.radiance);
                ImageRGB diff = m.image;
                for (size_t k = 0; k < diff.rgb.size(); ++k) diff.rgb[k] = 4.0f * std::abs(m.image.rgb[k] - ref.radiance.rgb[k]);
                const std::string name = strf("%s_%zu_%s_%u_%u_%g%s%s", row.scene.c_str(), rows.size(), solverName(c.solver),
                                              c.maxPatches, c.hemicube, c.tolerance, c.gpu ? (c.f64 ? "_gpu64" : "_gpu32") : "",
                                              c.threshold > 0 ? strf("_t%g", c.threshold).c_str() : "") +
                                         (c.directPixel ? strf("_pixel%u_spp%u", c.lightSamples, c.spp) : std::string()) +
                                         (c.refine ? strf("_r%u", c.refine) : std::string());
                writePng(o.dumpDir / (name + ".png"), width, height, toneMapSrgb8(m.image, exposure));
                writePng(o.dumpDir / (name + "_diff.png"), width, height, toneMapSrgb8(diff, exposure));
                if (rows.size() == first) writePng(o.dumpDir / (row.scene + "_reference.png"), width, height, toneMapSrgb8(ref.radiance, exposure));
            }
            rows.push_back(row);
            std::printf("| %s | %s | %s | %s | %s | %s | %zu | %zu | %u | %g | %s | %s | %u | %u | %.3f | %.3f | %.4f | %.4f | %.4f | %.4f |\n",
                        row.scene.c_str(), c.group.c_str(), c.preset.c_str(), c.gpu ? "gpu" : "cpu", solverName(c.solver),
                        !c.gpu || c.f64 ? "double" : "float", row.patches, row.elements, c.hemicube, c.tolerance,
                        c.directPixel ? "pixel" : "patch", c.directPixel ? std::to_string(c.lightSamples).c_str() : "-", c.spp,
                        c.refine, row.cpuSeconds, row.seconds,
                        row.error.meanRelativeError, row.error.relativeNoiseCorrectedRmse,
                        row.error.referenceNoiseRmse / std::max(row.error.referenceMean, 1e-30), row.error.meanRatio);
            std::fflush(stdout);
        }
        markPareto(rows, first);
    }
    writeCsv(o.csv, rows, device);
    log::info(strf("wrote %s: %zu rows in %.0f s (device %s, reference %u samples per pixel at %u px wide)",
                   o.csv.c_str(), rows.size(), since(start), device.c_str(), samples, width));
    return kExitOk;
}

}  // namespace luz
