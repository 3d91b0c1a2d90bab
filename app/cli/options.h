// The command line of CONVENTIONS.md: `luz render|view|bench|info` and their options, parsed
// strictly (a bad value is a UsageError, exit status 2).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/solvers.h"
#include "raytrace/accel/accel.h"
#include "render/refine_options.h"

namespace luz {

enum class Device { automatic, gpu, cpu };
enum class Precision { f32, f64 };
enum class Reflections { automatic, on, off };
// The image: direct light per pixel by shadow rays plus the solution's indirect light (pixel), or
// the radiosity B itself, Gouraud-shaded (patch, the course's pure radiosity).
enum class DirectMode { pixel, patch };

enum class Quality { draft, standard, high };

struct RenderOptions {
    std::string command = "render";
    std::filesystem::path scene;   // default scenes/cornell_box.gltf
    std::filesystem::path output;  // default out/<scene>.exr
    bool outputDefaulted = true;
    uint32_t width = 512, height = 0;  // height 0: from the camera's aspect ratio, else = width
    std::string camera;                // index or name; empty: the scene's first camera
    int sceneIndex = -1;               // --scene K: which glTF scene; -1: the file's `scene`
    Device device = Device::automatic;  // cli/stage_plan.h
    Solver solver = Solver::progressive;
    uint32_t hemicube = 0;             // 0: from the quality preset (then raised to the mesh: fitHemicubeToMesh)
    bool hemicubeFromPreset = false;   // applyQualityPreset chose it (no --hemicube)
    HemicubeRaster hemicubeRaster = HemicubeRaster::compute;  // --hemicube-raster: the device's hemicube faces
    float patchSize = 0.0f;            // metres; 0: use maxPatches
    uint32_t maxPatches = 0;           // 0: from the quality preset
    bool contacts = true;              // split at contacts, cull hidden patches (radiosity/mesh/contacts.h)
    double subdivideThreshold = 0.0;   // adaptive subdivision of elements (radiosity/mesh/subdivision.h); 0: off
    float minElementSize = 0.0f;       // metres; 0: at most 3 splits below a patch
    double tolerance = 1e-3;
    uint32_t maxIterations = 0;        // 0: the solver's default
    Precision precision = Precision::f32;
    Reflections reflections = Reflections::automatic;
    uint32_t maxDepth = 5;
    float minWeight = 0.01f;
    Accel accel = Accel::bvh;
    DirectMode direct = DirectMode::pixel;
    uint32_t causticRays = 32;         // --caustic-rays N: light rays per punctual light and patch (0: none)
    uint32_t lightSamples = 0;         // --light-samples N per pixel and emitter; 0: TraceOptions' default
    uint32_t spp = 0;                  // --spp N subpixel samples per pixel (render/raster/subpixel.h); 0: the preset's
    // --refine-spp N: pixels whose --spp samples disagree by more than --refine-contrast are
    // sampled again at N points (render/adaptive_samples.h); 0: none; unset: the preset's.
    std::optional<uint32_t> refineSpp;
    float refineContrast = kDefaultRefineContrast;
    Quality quality = Quality::standard;
    float exposure = 0.0f;             // 0: automatic (a white wall is not clipped)
    double sky = 1.0;                  // --sky L: uniform sky radiance for scenes with no emitter or light; 0: off
    std::filesystem::path stats;
    bool quiet = false;
    bool validation = false;           // also on with LUZ_VALIDATION=1
    std::string vkDevice;              // Vulkan device index or name (also LUZ_DEVICE)
    uint64_t memoryBudget = 0;         // bytes for a full form-factor matrix; 0: a quarter of memory
    uint32_t samples = 256;            // luz reference: paths per pixel
    // --emission-scale NAME=S,...: emitted radiance of the named emissive material (or its index)
    // times S, as luz view's light sliders set it (P prints them in this form).
    std::vector<std::pair<std::string, float>> emissionScale;

    // A free camera pose (what `luz view` prints): each given part overrides the chosen camera's.
    std::optional<glm::vec3> eye, lookAt, up;
    float yfovDegrees = 0.0f;          // 0: the camera's

    // `luz view` only.
    uint32_t frames = 0;               // --frames N: render N frames and exit; 0: until closed
    bool framesAfterSolve = false;     // --converge: the N frames start once the solve has stopped
    std::filesystem::path screenshot;  // --screenshot OUT.png (OUT.exr beside it) after the last frame
    std::filesystem::path screenshotDir = ".";  // --screenshot-dir DIR: where F12 writes
    bool vsync = true;                 // --no-vsync
    bool wireframe = false;            // --wireframe: start with the patch (or element) wireframe on
    bool printCamera = false;          // --print-camera: print the camera's luz render options at exit
    uint32_t resizeWidth = 0, resizeHeight = 0;  // --resize-to WxH: scripted resize halfway through --frames
    double sliceMilliseconds = 8.0;    // --slice-ms: solver time between two frames
    uint32_t rayStride = 0;            // --ray-stride: the device ray pass's block side (0: from its budget)
};

// Parses argv (argv[0] is the program). Throws UsageError. `--help` sets command to "help".
RenderOptions parseCommandLine(int argc, const char* const* argv);

// --spp's default in every preset: measured on the Cornell box and hard_light (docs/antialiasing.md,
// docs/tradeoff.md); luz view sums as many while the camera rests.
inline constexpr uint32_t kDefaultSpp = 4;

// Fills the preset-dependent defaults (hemicube, maxPatches) from quality.
void applyQualityPreset(RenderOptions& options);

// The hemicube resolution a mesh of `patches` patches needs: at least `atLeast`, and at least 24
// cells per patch over the hemicube's 3 n^2 (n >= sqrt(8 patches)), rounded up to a multiple of 16.
// A receiver smaller than a cell is aliased: it gets a whole cell's delta form factor or none, so
// with the resolution held at 128 a finer mesh made the Cornell box worse, not better (--direct
// patch, 128 x 128 against the 131 072-path reference: 2.54 % MRE at 7 819 patches, 3.52 % at
// 14 559; 2.16 % at 14 559 with 176, 1.87 % with 256, 1.82 % with 352). 24 is what the draft and
// default presets have (500 / 64, 2 000 / 128: 256 gives the default image no gain, 1.75 against
// 1.73 % at 256 x 256); at 8 000 patches 6 a patch left the small pieces along contacts aliased
// (the short block's foot 1.2-1.8x too bright), and 256 took --quality high from 1.27 % to 0.99 %.
uint32_t hemicubeForPatches(uint32_t atLeast, size_t patches);

// After meshing: a hemicube the preset chose, raised by hemicubeForPatches (with a log line); one
// given by --hemicube is kept as given.
void fitHemicubeToMesh(RenderOptions& options, size_t patches);

std::string usageText();

}  // namespace luz
