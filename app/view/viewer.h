// luz view end to end: the window, swapchain, scene and present passes, overlay, camera and the
// live solve, and the frame loop that ties them (solve slice, raster, optional CPU ray pass,
// tone map, overlay, present). `luz view` and `luz bench view` both run it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cli/options.h"
#include "scene/scene.h"

namespace luz::view {

// Everything a run measured, for --stats, the benchmark and tests.
struct ViewReport {
    uint64_t frames = 0;
    std::vector<double> frameMs;  // wall time of every frame (start to start)
    uint64_t solveDoneFrame = 0;  // first frame after the solve stopped (0: it did not)
    uint64_t framesBeforeSolveDone = 0;  // frames presented while the solve was still running
    size_t firstFrameElements = 0, elements = 0;  // --subdivide-threshold: elements drawn in the first frame, at exit
    uint32_t iterations = 0;
    double measure = 0.0;         // unshot fraction or residual at exit
    bool converged = false;
    uint64_t rowsMade = 0, rowsRemade = 0;
    uint32_t swapchainRecreations = 0;
    uint32_t width = 0, height = 0;  // framebuffer at exit
    uint32_t validationErrors = 0;
    std::string device;
    bool directPixel = false;     // the L toggle at exit (--direct pixel)
    double directProgress = 0.0;  // share of the last frame's view given its per-pixel direct light (0..1)
    uint32_t samplesPerPixel = 1;  // --spp
    uint32_t samplesSummed = 0;    // of them, those the last frame's still view had summed (0 with --spp 1)
    size_t refinedPixels = 0;      // --refine-spp: the still view's pixels picked to be sampled again
    double refineProgress = 0.0;   // the share of them done (0 until every --spp sample is summed; 1: none to do)
};

// Called once per frame after it was presented (frame index from 0, solve stopped?); returns
// false to end the run. The benchmark drives the reflection toggle through `setReflections`.
struct FrameHook {
    std::function<bool(uint64_t frame, bool solveDone)> afterFrame;
};

class Viewer {
public:
    explicit Viewer(const RenderOptions& options);
    ~Viewer();
    // Runs until the window closes, Esc, --frames, or the hook says stop. Throws luz::Error on a
    // Vulkan validation error (after the run) or any failure.
    ViewReport run(const FrameHook& hook = {});
    void setReflections(bool on);
    bool reflections() const;  // the panel's reflections toggle now
    // The L toggle (--direct pixel or patch), and the share of the view given its per-pixel direct
    // light in the frame just presented (0..1; 0 while the solve runs or the camera moves).
    void setDirectPixel(bool on);
    double directProgress() const;
    // --spp: the samples the still view has summed (0 with --spp 1), and N.
    uint32_t samplesSummed() const;
    double refineProgress() const;  // see ViewReport
    uint32_t samplesPerPixel() const;
    // The frame just presented, part by part (CPU wall time and GPU timestamps, milliseconds):
    // valid inside FrameHook::afterFrame, for `luz bench view`'s profile.
    const std::vector<std::pair<std::string, double>>& frameStages() const;
    // The camera now, and a jump to another (the benchmark's moving view), as a glTF camera key does.
    Camera camera() const;
    void setCamera(const Camera& camera);

private:
    struct State;
    std::unique_ptr<State> s_;
};

}  // namespace luz::view
