// luz view's panel: what the overlay shows and which controls it has, as Dear ImGui calls with no
// backend (a test builds it in a headless ImGui context and measures it). Small by default: the
// frame and solve status and the buttons; the display settings, solve figures, light sliders and
// timings sit under "details", which opens on a click. The panel keeps its title bar on screen whatever the window's size did.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "view/live_solver.h"

namespace luz::view {

// What the panel shows.
struct PanelInfo {
    double frameMs = 0.0;                 // median of the last frames
    LiveSolverStats solve;
    std::vector<std::pair<std::string, double>> stageMs;  // GPU and CPU time per stage, last frame
    double solveSliceMs = 0.0, rayPassMs = 0.0;             // last frame's solve slice and ray pass
    uint32_t width = 0, height = 0;
    std::string device;
    std::string lastScreenshot;
    std::string screenshotDir;              // where F12 writes (--screenshot-dir)
    bool rayOnGpu = false;
    size_t rayPixels = 0;                   // pixels the reflection pass replaced, last frame
    bool solveDone = false;                 // --direct pixel's shadow rays wait for the solve
    double directProgress = 0.0;            // share of the view's pixels given their direct light (0..1)
    uint32_t samplesPerPixel = 1;           // --spp
    uint32_t samplesSummed = 0;             // of them, summed for the still view
    size_t refinedPixels = 0;               // --refine-spp: the still view's pixels sampled again ...
    double refineProgress = 0.0;            // ... and the share of them done
    std::vector<std::string> emitterNames;  // emissive materials, in emissionScale order
    size_t elements = 0;                    // --subdivide-threshold: the elements shown (0: patches)
};

// Exposure is set in stops around a reference (the automatic exposure, or --exposure): a click
// anywhere on the slider changes it by at most 2^kExposureStops, never to an absurd value.
constexpr float kExposureStops = 6.0f;

// What the user can change (read and written by the panel).
struct PanelControls {
    bool visible = true;  // F1 or Tab
    bool reflections = false;
    // --direct pixel (L): once the solve is done and while the camera rests, each pixel's direct
    // light by shadow rays accumulates over the frames; a moving camera shows the radiosity.
    bool directPixel = true;
    bool wireframe = false;
    bool autoExposure = true;      // the reference follows the image (brightest non-emitter at 1)
    float referenceExposure = 1.0f;
    float exposureStops = 0.0f;    // in [-kExposureStops, kExposureStops]
    bool paused = false;
    std::vector<float> emissionScale;  // per emitter of PanelInfo::emitterNames
    // One-shot requests, set by buttons.
    bool restart = false, screenshot = false, emissionChanged = false, printCamera = false;
    // The exposure applied to the image: reference * 2^stops.
    float exposure() const;
};

// The ray pass's name, in the panel and the stage timings alike: what runs, not what could.
const char* rayPassName(bool onGpu);

// Between ImGui::NewFrame and ImGui::Render.
void buildPanel(const PanelInfo& info, PanelControls& controls);

}  // namespace luz::view
