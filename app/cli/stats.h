// The --stats JSON object (CONVENTIONS.md): patches, hemicube, solver, device, iterations,
// residual, unshot_fraction, and seconds per stage. Unknown figures are null.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace luz {

struct RunStats {
    std::string scene;
    size_t patches = 0;
    size_t triangles = 0;          // scene triangles after loading (strips and fans expanded)
    uint32_t sceneIndex = 0;       // which glTF scene of the file was rendered
    size_t degenerateTriangles = 0;
    size_t patchesCut = 0;     // split along contacts (radiosity/mesh/contacts.h)
    size_t patchesHidden = 0;  // culled as hidden inside closed geometry
    size_t elements = 0;       // receiving elements (radiosity/elements/elements.h): = patches without subdivision
    uint32_t subdivisionPasses = 0;  // adaptive subdivision passes that split something
    uint32_t hemicube = 0;
    std::string solver;
    std::string device;            // the Vulkan device name, or "cpu"
    std::string formFactorDevice;  // where each radiosity stage ran
    std::string solveDevice;
    std::optional<uint32_t> iterations;
    std::optional<double> residual;
    std::optional<double> unshotFraction;
    std::optional<bool> converged;
    std::string precision;
    uint32_t width = 0, height = 0;
    uint64_t formFactorBytes = 0;
    // Progressive with every row made first: receivers whose factors summed above 1 (their
    // hemisphere) before the column bound (radiosity/solve/shooting/shot_balance.h), and the largest sum.
    size_t receiversAboveHemisphere = 0;
    double largestReceiverSum = 0.0;
    size_t reflectionPixels = 0;   // pixels the ray pass replaced
    uint64_t rays = 0;
    size_t lights = 0;              // KHR_lights_punctual lights
    double sky = 0.0;               // radiance of the uniform sky added (0: none)
    std::optional<double> skyFraction;  // area-weighted mean F_i,sky when the sky was added
    size_t groupedPatches = 0;      // patches made of several small input triangles
    uint64_t shadowRays = 0;        // the lights' first shot onto patches (plus highlights, in the ray pass)
    std::string direct = "pixel";   // --direct: the image's direct light per pixel or from the patches
    uint32_t lightSamples = 0;      // --direct pixel: shadow rays per shading point and emitter
    uint32_t spp = 1;               // --spp: subpixel samples per pixel (seconds "antialiasing": what 2..N cost)
    uint32_t refineSpp = 0;         // --refine-spp: samples of a pixel sampled again (seconds "refine")
    size_t refinedPixels = 0;       // how many were
    uint64_t refinePrimaryRays = 0; // their first hits cast on the CPU (the device rasterizes them)
    uint64_t causticRays = 0;       // the lights' light rays through glass and curved mirrors (caustic_light.h)
    uint64_t directShadowRays = 0;  // --direct pixel: its shadow and sky rays (also in shadowRays)
    std::optional<double> shadowTestsPerRay;  // ray-triangle tests per shadow ray (light buffers)
    // The ray pass: where it ran ("cpu", the Vulkan device name, or "none" when it did not run),
    // its accelerator and what the rays cost (tests per ray over the rays cast).
    std::string reflectionDevice = "none";
    std::string accel;
    uint64_t primaryRays = 0;       // from the visibility buffer: not cast, not in `rays`
    uint64_t reflectionRays = 0, transmissionRays = 0;
    double boxTestsPerRay = 0.0, triangleTestsPerRay = 0.0, cellVisitsPerRay = 0.0;
    double raysPerSecond = 0.0;     // rays / the pass's tracing time
    uint64_t peakDeviceBytes = 0;   // Vulkan memory luz held at most
    uint64_t peakHostBytes = 0;     // resident set at most
    std::map<std::string, std::optional<double>> seconds;  // load, form_factors, solve, ...
    std::optional<double> gpuRasterSeconds;
    bool validation = false;  // the Khronos validation layer was on
    uint32_t validationErrors = 0;
};

// Writes the JSON atomically (temporary file + rename).
void writeStats(const std::filesystem::path& path, const RunStats& stats);

}  // namespace luz
