// Strict parsing of luz's command line.
#include "cli/options.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "raytrace/whitted_cpu.h"

namespace luz {
namespace {

uint32_t parseUint(const std::string& flag, const std::string& text, uint32_t min, uint32_t max) {
    uint64_t v = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || v < min || v > max)
        throw UsageError(flag + ": expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                         "], got '" + text + "'");
    return uint32_t(v);
}

double parseDouble(const std::string& flag, const std::string& text, double min, double max) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < min || v > max)
        // %g: "[1e-15, 1]", not std::to_string's "[0.000000, 1.000000]", which read as if 0 were allowed.
        throw UsageError(strf("%s: expected a number in [%g, %g], got '%s'", flag.c_str(), min, max, text.c_str()));
    return v;
}

template <typename E>
E parseChoice(const std::string& flag, const std::string& text, const std::map<std::string, E>& choices) {
    if (auto it = choices.find(text); it != choices.end()) return it->second;
    std::string names;
    for (const auto& [k, v] : choices) names += (names.empty() ? "" : "|") + k;
    throw UsageError(flag + ": expected " + names + ", got '" + text + "'");
}

glm::vec3 parseVec3(const std::string& flag, const std::string& text) {
    glm::vec3 v;
    size_t start = 0;
    for (int k = 0; k < 3; ++k) {
        const size_t comma = text.find(',', start);
        if ((k < 2) != (comma != std::string::npos))
            throw UsageError(flag + ": expected three comma-separated numbers X,Y,Z, got '" + text + "'");
        v[k] = float(parseDouble(flag, text.substr(start, comma == std::string::npos ? std::string::npos : comma - start),
                                 -1e30, 1e30));
        start = comma + 1;
    }
    return v;
}

std::vector<std::pair<std::string, float>> parseEmissionScale(const std::string& flag, const std::string& text) {
    std::vector<std::pair<std::string, float>> scales;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t comma = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, comma - start);
        const size_t eq = item.rfind('=');
        if (eq == std::string::npos || eq == 0)
            throw UsageError(flag + ": expected MATERIAL=SCALE[,MATERIAL=SCALE...], got '" + text + "'");
        scales.emplace_back(item.substr(0, eq), float(parseDouble(flag, item.substr(eq + 1), 0.0, 1e6)));
        start = comma + 1;
    }
    return scales;
}

}  // namespace

std::string usageText() {
    return R"(luz: hemicube radiosity and Whitted ray tracing on Vulkan

usage:
  luz render [SCENE.gltf|.glb] [options]   render to EXR (linear radiance) + PNG
  luz view   [SCENE] [options]             interactive walkthrough, live progressive solve
  luz bench cpu [SCENE] [--patches 500,2000,8000] [--hemicubes 64,128,256] [--csv F]
                                           CPU reference radiosity timings
  luz bench gpu [SCENE] [--patches ...] [--hemicubes ...] [--markdown F] [--no-cpu]
                                           GPU vs CPU radiosity stages, in one run
  luz bench hemicube [SCENE] [--patches N] [--hemicube N] [--runs N] [--rows N]
                     [--hemicube-raster compute|raster] [--no-cpu] [--markdown F]
                                           hemicube rows/s: device compute and raster, CPU
  luz bench rays [SCENE] [--width W] [--patches N] [--repeats R] [--accel bvh,grid,none]
                 [--max-depth D] [--direct pixel|patch] [--no-cpu] [--no-gpu] [--markdown F]
                                           ray pass rays/s, GPU vs CPU, per accelerator
  luz bench tradeoff [SCENE...] [--quick] [--csv F] [--cache DIR] [--width W] [--samples N]
                     [--no-gpu] [--dump DIR]
                                           speed/accuracy study against the path-traced
                                           reference (docs/tradeoff.md)
  luz reference [SCENE] [-o OUT.exr] [--samples N] [--width W --height H] [--scene K]
                [--camera K] [--eye ... --yfov D] [--sky L] [--accel A] [--stats F]
                                           path-traced ground truth (CPU): OUT.exr, its
                                           standard error OUT.stderr.exr, and a PNG; the
                                           scene, camera and sky luz render would use
  luz bench view [SCENE] [--frames N] [--spp N] [--markdown F]
                                           frame times of luz view (needs a display or xvfb-run)
  luz info                                 Vulkan devices and what luz would use

options:
  -o OUT.exr                   output (default out/<scene>.exr; the PNG is written beside it)
  --width W --height H         image size (default 512, height from the camera's aspect)
  --camera K                   glTF camera index or name (default: the first, else a framing view)
  --scene K                    which of the file's glTF scenes (default: the file's "scene", else 0)
  --eye X,Y,Z --look-at X,Y,Z --up X,Y,Z --yfov DEGREES
                               a free camera pose, overriding the chosen camera's (luz view's P key
                               prints the current one in this form)
  --device auto|gpu|cpu        where radiosity stages and the ray pass run (default auto: the
                               Vulkan device when it is a GPU; on a CPU driver such as lavapipe each
                               stage where luz measured the device slower runs on the CPU; luz info
                               and stage_devices in --stats say where)
  --solver progressive|jacobi|gauss-seidel|direct   (default progressive)
  --hemicube N                 hemicube resolution, even, 8..2048 (default by --quality, raised to
                               sqrt(8 x patches) for finer meshes)
  --hemicube-raster compute|raster
                               how the device rasterizes the hemicube faces (same cells either
                               way): a compute shader into a visibility buffer (default; faster
                               on lavapipe) or the fixed-function pipeline into an item buffer
  --patch-size METRES | --max-patches N            meshing (default by --quality)
  --contacts on|off            split patches where surfaces meet or cross and cull the parts
                               hidden inside closed geometry: no light leaks (default on)
  --subdivide-threshold T      patches and elements: light is shot from the patches and received
                               by elements, split four ways after each solve where B varies by
                               more than T times the brightest non-emitter's B (0: off, default;
                               0.05 is a good start; luz render: every solver, jacobi, gauss-seidel
                               and direct with a patches x elements matrix; luz view: progressive;
                               docs/elements.md)
  --min-element-size METRES    elements are not split below this edge length (default: 3 splits
                               below a patch, 1/8 of its size)
  --tolerance T                residual / unshot fraction to stop at (default 1e-3)
  --max-iterations N           iteration (or shot) limit (default: solver's own)
  --precision float|double     solve precision on the GPU (CPU solvers use double)
  --reflections auto|on|off --max-depth D --min-weight W --accel bvh|grid|none
                               Whitted pass for mirrors and glass (auto: only if a material is
                               specular), ray tree depth (GPU: at most 16) and weight cuts; the
                               radiosity's paths through mirrors and glass take the same cuts
                               (extended form factors, both devices; --max-depth 0: they absorb)
  --direct pixel|patch         the image: direct light at every visible point by shadow rays (to
                               points on the emitters, to each punctual light, and the sky's by
                               visibility rays), indirect light from the radiosity solution
                               (pixel, default); or the radiosity itself, Gouraud-shaded (patch)
  --light-samples N            --direct pixel: shadow rays per pixel and emitter (default by
                               --quality), one stratified set shared out over its --spp samples
  --caustic-rays N             light rays per punctual light and patch through glass and curved
                               mirrors into the radiosity's first shot (caustics; default 32,
                               0: none)
  --spp N                      samples per pixel, at N stratified points of its area (box filter:
                               the raster and ray passes once per point; default 4)
  --refine-spp N               --direct pixel: a pixel whose --spp samples differ by more than
                               --refine-contrast C in a channel ((max - min) / (max + min), default
                               0.25) is sampled again at N new points, as many light samples each
                               as an --spp sample (default 32; 0: none)
  --quality draft|default|high presets: draft 500 patches / hemicube 64, default 2000 / 128,
                               high 8000 / 256 with 64 light samples (else 16), all --spp 4
                               --refine-spp 32 (cost and accuracy: docs/tradeoff.md)
  --exposure E                 PNG exposure (default: brightest non-emitter surface at 1)
  --sky L                      a scene with no emitter and no punctual light is lit by a uniform
                               sky of radiance L (default 1; 0: no sky, the image is black)
  --emission-scale M=S,...     emitted radiance of emissive material M (name or index) times S
                               (luz view's light sliders; its P key prints them in this form)
  --stats STATS.json           write timings and solver figures as one JSON object
  --memory-budget MIB          budget for a full form-factor matrix (default: a quarter of RAM)
  --vk-device K                Vulkan device index or name (also LUZ_DEVICE)
  --validation                 Khronos validation layer on (also LUZ_VALIDATION=1)
  --samples N                  luz reference: paths per pixel (default 256)
  --quiet                      no progress on stderr
  --help                       this text

luz view only (the window; keys: WASD/QE fly, right mouse button look, Shift faster, 1-9 glTF
cameras, P print the view as luz render options, Space pause/resume solve, R restart solve,
F12 screenshot, F1 or Tab hide/show the panel, Esc quit):
  --screenshot-dir DIR         where F12 writes luz_view_<scene>_<date>-<time>.png and .exr
                               (default: the current directory)
  --no-vsync                   present immediately (default: vsync)
  --wireframe                  start with the wireframe on: patch outlines, or with
                               --subdivide-threshold the elements (the panel toggles it)
  --frames N                   render N frames and exit (for scripts and tests)
  --converge                   with --frames: count the N frames from when the solve has stopped
  --screenshot OUT.png         after the last frame write OUT.png and OUT.exr (linear radiance)
  --print-camera               print the camera as luz render options at exit
  --resize-to WxH              scripted window resize halfway through --frames (tests)
  --slice-ms MS                least solver time between two frames (default 8; with reflections
                               the solve takes as long as the ray pass, which cannot starve it)
  --ray-stride N               the window's ray pass: on the device, trace 1 pixel of every N x N
                               block per frame (0, default: N from a 40 ms budget; docs/view.md);
                               1 also lifts the CPU twin's budget (every pending tree each frame)

exit status: 0 success, 1 scene or runtime error, 2 bad arguments
)";
}

RenderOptions parseCommandLine(int argc, const char* const* argv) {
    RenderOptions o;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) throw UsageError("no command given (render, view, reference, bench, info; see luz --help)");
    size_t i = 0;
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        o.command = "help";
        return o;
    }
    o.command = args[i++];
    if (o.command != "render" && o.command != "view" && o.command != "bench" && o.command != "info" &&
        o.command != "reference")
        throw UsageError("unknown command '" + o.command + "' (render, view, reference, bench, info; see luz --help)");
    bool sawPatchSize = false, sawMaxPatches = false, sawScene = false;
    std::vector<std::string> viewOnly;
    auto value = [&](const std::string& flag) -> std::string {
        if (i >= args.size()) throw UsageError(flag + ": missing value");
        return args[i++];
    };
    while (i < args.size()) {
        const std::string a = args[i++];
        if (a == "--help" || a == "-h") o.command = "help";
        else if (a == "-o" || a == "--output") o.output = value(a), o.outputDefaulted = false;
        else if (a == "--width") o.width = parseUint(a, value(a), 1, 16384);
        else if (a == "--height") o.height = parseUint(a, value(a), 1, 16384);
        else if (a == "--camera") o.camera = value(a);
        else if (a == "--scene") o.sceneIndex = int(parseUint(a, value(a), 0, 1'000'000));
        else if (a == "--device") o.device = parseChoice<Device>(a, value(a), {{"auto", Device::automatic}, {"gpu", Device::gpu}, {"cpu", Device::cpu}});
        else if (a == "--solver")
            o.solver = parseChoice<Solver>(a, value(a), {{"progressive", Solver::progressive}, {"jacobi", Solver::jacobi},
                                                         {"gauss-seidel", Solver::gaussSeidel}, {"direct", Solver::direct}});
        else if (a == "--hemicube") {
            o.hemicube = parseUint(a, value(a), 8, 2048);
            if (o.hemicube % 2) throw UsageError("--hemicube: must be even (side faces are N x N/2), got " + std::to_string(o.hemicube));
        } else if (a == "--hemicube-raster")
            o.hemicubeRaster = parseChoice<HemicubeRaster>(a, value(a), {{"compute", HemicubeRaster::compute},
                                                                         {"raster", HemicubeRaster::raster}});
        else if (a == "--patch-size") o.patchSize = float(parseDouble(a, value(a), 1e-9, 1e9)), sawPatchSize = true;
        else if (a == "--max-patches") o.maxPatches = parseUint(a, value(a), 1, 4'000'000), sawMaxPatches = true;
        else if (a == "--subdivide-threshold") o.subdivideThreshold = parseDouble(a, value(a), 0.0, 1e3);
        else if (a == "--min-element-size") o.minElementSize = float(parseDouble(a, value(a), 1e-9, 1e9));
        else if (a == "--contacts") o.contacts = parseChoice<bool>(a, value(a), {{"on", true}, {"off", false}});
        else if (a == "--tolerance") o.tolerance = parseDouble(a, value(a), 1e-15, 1.0);
        else if (a == "--max-iterations") o.maxIterations = parseUint(a, value(a), 1, 2'000'000'000);
        else if (a == "--precision")
            o.precision = parseChoice<Precision>(a, value(a), {{"float", Precision::f32}, {"double", Precision::f64}});
        else if (a == "--reflections")
            o.reflections = parseChoice<Reflections>(a, value(a), {{"auto", Reflections::automatic}, {"on", Reflections::on},
                                                                   {"off", Reflections::off}});
        else if (a == "--max-depth") o.maxDepth = parseUint(a, value(a), 0, 64);
        else if (a == "--min-weight") o.minWeight = float(parseDouble(a, value(a), 0.0, 1.0));
        else if (a == "--accel")
            o.accel = parseChoice<Accel>(a, value(a), {{"bvh", Accel::bvh}, {"grid", Accel::grid}, {"none", Accel::none}});
        else if (a == "--direct")
            o.direct = parseChoice<DirectMode>(a, value(a), {{"pixel", DirectMode::pixel}, {"patch", DirectMode::patch}});
        else if (a == "--light-samples") o.lightSamples = parseUint(a, value(a), 1, 4096);
        else if (a == "--caustic-rays") o.causticRays = parseUint(a, value(a), 0, 65536);
        else if (a == "--spp") o.spp = parseUint(a, value(a), 1, 1024);
        else if (a == "--refine-spp") o.refineSpp = parseUint(a, value(a), 0, 1024);
        else if (a == "--refine-contrast") o.refineContrast = float(parseDouble(a, value(a), 0.0, 1.0));
        else if (a == "--quality")
            o.quality = parseChoice<Quality>(a, value(a), {{"draft", Quality::draft}, {"default", Quality::standard},
                                                           {"high", Quality::high}});
        else if (a == "--exposure") o.exposure = float(parseDouble(a, value(a), 1e-30, 1e30));
        else if (a == "--sky") o.sky = parseDouble(a, value(a), 0.0, 1e30);
        else if (a == "--stats") o.stats = value(a);
        else if (a == "--memory-budget") o.memoryBudget = uint64_t(parseUint(a, value(a), 1, 1u << 30)) << 20;
        else if (a == "--vk-device") o.vkDevice = value(a);
        else if (a == "--samples") o.samples = parseUint(a, value(a), 1, 1u << 24);
        else if (a == "--validation") o.validation = true;
        else if (a == "--quiet" || a == "-q") o.quiet = true;
        else if (a == "--eye") o.eye = parseVec3(a, value(a));
        else if (a == "--look-at") o.lookAt = parseVec3(a, value(a));
        else if (a == "--up") o.up = parseVec3(a, value(a));
        else if (a == "--yfov") o.yfovDegrees = float(parseDouble(a, value(a), 0.01, 179.0));
        else if (a == "--frames") o.frames = parseUint(a, value(a), 1, 100'000'000), viewOnly.push_back(a);
        else if (a == "--converge") o.framesAfterSolve = true, viewOnly.push_back(a);
        else if (a == "--screenshot") o.screenshot = value(a), viewOnly.push_back(a);
        else if (a == "--screenshot-dir") o.screenshotDir = value(a), viewOnly.push_back(a);
        else if (a == "--emission-scale") o.emissionScale = parseEmissionScale(a, value(a));
        else if (a == "--no-vsync") o.vsync = false, viewOnly.push_back(a);
        else if (a == "--wireframe") o.wireframe = true, viewOnly.push_back(a);
        else if (a == "--print-camera") o.printCamera = true, viewOnly.push_back(a);
        else if (a == "--ray-stride") o.rayStride = parseUint(a, value(a), 0, 4), viewOnly.push_back(a);
        else if (a == "--slice-ms") o.sliceMilliseconds = parseDouble(a, value(a), 0.1, 10000.0), viewOnly.push_back(a);
        else if (a == "--resize-to") {
            const std::string v = value(a);
            const size_t x = v.find('x');
            if (x == std::string::npos) throw UsageError("--resize-to: expected WxH, got '" + v + "'");
            o.resizeWidth = parseUint(a, v.substr(0, x), 1, 16384);
            o.resizeHeight = parseUint(a, v.substr(x + 1), 1, 16384);
            viewOnly.push_back(a);
        }
        else if (!a.empty() && a[0] == '-') throw UsageError("unknown option '" + a + "' (see luz --help)");
        else if (!sawScene) o.scene = a, sawScene = true;
        else throw UsageError("unexpected argument '" + a + "' (one scene at a time)");
    }
    if (!viewOnly.empty() && o.command != "view" && o.command != "help")
        throw UsageError(viewOnly.front() + ": an option of luz view only");
    // The window samples each pixel once (its still-camera accumulation of subpixel samples is not
    // built): say so rather than ignore the option.
    if (o.framesAfterSolve && !o.frames) throw UsageError("--converge: needs --frames N (the frames after the solve)");
    if (o.resizeWidth && !o.frames)
        throw UsageError("--resize-to: needs --frames N (it happens halfway through them)");
    if (!o.screenshot.empty() && o.screenshot.extension() != ".png")
        throw UsageError("--screenshot: the file must end in .png (the EXR is written beside it)");
    if (o.eye && o.lookAt && *o.eye == *o.lookAt) throw UsageError("--look-at: must differ from --eye");
    if (sawPatchSize && sawMaxPatches) throw UsageError("--patch-size and --max-patches are alternatives: give one");
    if (!sawScene) {
        // scenes/cornell_box.gltf relative to the working directory, else the one luz ships.
        o.scene = "scenes/cornell_box.gltf";
        if (!std::filesystem::exists(o.scene)) o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / o.scene;
    }
    if (o.outputDefaulted) {
        // A scene given as "scenes/" has no stem: the name is then the folder's (the loader says
        // what is wrong with the scene itself; -o was not given and is not blamed).
        std::string stem = o.scene.stem().string();
        if (stem.empty() || stem == ".") stem = o.scene.parent_path().filename().string();
        if (stem.empty() || stem == "." || stem == "..") stem = "scene";
        o.output = std::filesystem::path("out") / (stem + (o.command == "reference" ? ".reference.exr" : ".exr"));
    } else if (o.output.extension() != ".exr") {
        throw UsageError("-o: the output must end in .exr (the PNG is written beside it), got '" + o.output.string() + "'");
    }
    return o;
}

void applyQualityPreset(RenderOptions& o) {
    struct Preset {
        uint32_t hemicube, maxPatches, lightSamples, spp;
    };
    // On the trade study's Pareto front (docs/tradeoff.md): the radiosity's error is set by the
    // patch count once the hemicube has about 24 cells per patch (hemicubeForPatches; draft's and
    // default's are that; high's 8000 / 128 was 6 a patch, whose small pieces along contacts were
    // aliased: 256 took its image from 1.27 % to 0.99 % MRE at 256 x 256 against the 131 072-path
    // reference, for 1.4x the time). With --direct pixel the rest is the
    // pixels' own: four subpixel samples sharing the pixel's light samples cost what one did and
    // took the Cornell box from 5.8 % to 4.0 % MRE (hard_light 12.8 % to 11.9 %); high's 64 light
    // samples take the direct light's noise down where a small emitter makes it the largest error.
    const Preset p = o.quality == Quality::draft  ? Preset{64, 500, TraceOptions::kDefaultLightSamples, kDefaultSpp}
                     : o.quality == Quality::high ? Preset{256, 8000, 64, kDefaultSpp}
                                                  : Preset{128, 2000, TraceOptions::kDefaultLightSamples, kDefaultSpp};
    if (!o.hemicube) o.hemicube = p.hemicube, o.hemicubeFromPreset = true;
    if (!o.spp) o.spp = p.spp;
    if (!o.refineSpp) o.refineSpp = kDefaultRefineSpp;
    if (!o.lightSamples) o.lightSamples = p.lightSamples;
    if (!o.maxPatches && !(o.patchSize > 0.0f)) o.maxPatches = p.maxPatches;
}

uint32_t hemicubeForPatches(uint32_t atLeast, size_t patches) {
    const double cells = std::ceil(std::sqrt(8.0 * double(patches)) / 16.0) * 16.0;
    return uint32_t(std::clamp(cells, double(atLeast), 2048.0));
}

void fitHemicubeToMesh(RenderOptions& o, size_t patches) {
    if (!o.hemicubeFromPreset) return;
    const uint32_t fitted = hemicubeForPatches(o.hemicube, patches);
    if (fitted == o.hemicube) return;
    log::info(strf("hemicube %u for %zu patches (the preset's %u would alias patches smaller than a cell; "
                   "--hemicube N sets it)", fitted, patches, o.hemicube));
    o.hemicube = fitted;
}

}  // namespace luz
