// luz view's ray pass as the frame loop sees it (docs/view.md). Which image a frame shows:
// --direct pixel's once the solve is done and the camera rests (every visible pixel's tree, its
// direct light by shadow rays over the solution without its direct part), else the radiosity with
// its mirrors and glass traced (--direct patch's trees). What that takes: the trace scene with both
// corner radiances (made once per solution), the tracers built on it (one accelerator for the run),
// and the pass that runs, the device's (view/rays/device_ray_pass) or the CPU twin's
// (view/rays/host_ray_pass, its trees written into the scene target through the device pass's composite
// step), each tracing a budgeted share a frame and drawing nothing more once the view is complete.
// With --spp N it also antialiases the still view: once the target holds a whole sample, that
// sample goes into the sum (view/still/subpixel_sum.h) and the next subpixel sample is drawn and traced
// in the same budgeted way, the window showing the mean of the samples summed, until all N are:
// then luz render's --spp N image, and with --direct pixel and --refine-spp its pixels whose
// samples disagree sampled again (view/still/still_refinement.h): then luz render's default image.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "cli/options.h"
#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "raytrace/whitted_gpu.h"
#include "render/antialiased_image.h"
#include "render/image.h"
#include "render/raster/gouraud_raster.h"
#include "scene/scene.h"
#include "view/rays/device_ray_pass.h"
#include "view/rays/host_ray_pass.h"
#include "view/still/still_refinement.h"
#include "view/still/subpixel_sum.h"

namespace luz::vk {
class Context;
class GpuTimer;
}  // namespace luz::vk

namespace luz::view {

class ScenePass;

using FrameStages = std::vector<std::pair<std::string, double>>;  // name, milliseconds

// The trace scene's corner radiance for a mode, from the vertex values of the shown mesh
// (radianceFromRadiosity): direct false, the solution shown; true, that solution without its
// direct light (raytrace/light/indirect_light.h). `textured` gets the textured vertices' irradiance.
using TraceRadianceFn = std::function<std::vector<glm::vec3>(bool direct, std::vector<glm::dvec3>& textured)>;

struct RayFrameInputs {
    bool reflections = false;   // the panel's toggle
    bool wireframe = false;     // the patch outlines over the plain scene pass
    bool directActive = false;  // --direct pixel (L) and the solve done
    glm::mat4 clip{1.0f};       // the camera's clip-from-world (a new one: the view moved)
    Camera camera;
};

// What a frame records (prepare's plan).
struct RayFrame {
    enum class Draw { plain, keep, hostTrees, device };
    Draw draw = Draw::plain;  // plain: the caller draws the scene pass; keep: nothing, the target is whole
    bool allPixels = false;   // every visible pixel traced (--direct pixel at rest)
    bool onlyNew = false;     // device: the target holds this view's composite; only the new trees
    glm::mat4 rasterClip{1.0f};  // what the scene pass draws with: the camera's, shifted to the sample
    // The window shows the sum of `summed` whole samples (the present pass scales it by 1 / summed)
    // instead of the scene target; 0: the target.
    uint32_t summed = 0;
};

class WindowRayPass {
public:
    // onGpu: the device pass (cli/stage_plan.h), else the CPU twin. scene and options must outlive it.
    WindowRayPass(vk::Context& context, const Scene& scene, const RenderOptions& options, bool onGpu, glm::vec3 sky);

    // A new solution is shown (both radiances stale).
    void solutionChanged() { solutionStale_ = sumStale_ = true; }
    // A new mesh or new emitter strengths: the trace scene and all built on it are made again.
    void reset();
    // The scene target was made again (a resize): nothing of it is current.
    void targetsRecreated();

    // Before recording the frame: the trace scene and tracers for this frame's mode, and the CPU
    // twin's trees (its raster and visibility readback in a submission of their own). stages gets
    // the CPU parts' times.
    RayFrame prepare(const RayFrameInputs& in, const PatchMesh& shown, std::span<const float> emissionScale,
                     const TraceRadianceFn& radiance, ScenePass& scenePass, FrameStages& stages);
    // Records the plan into the frame's command buffer (a plain plan records nothing).
    void record(VkCommandBuffer cmd, const RayFrame& frame, ScenePass& scenePass, const RayFrameInputs& in,
                vk::GpuTimer& timer);
    // After the frame's fence: the device pass's GPU time (negative: unknown) sets its stride.
    void finished(const RayFrame& frame, double rayGpuMs, FrameStages& stages);

    // The view with every pending tree traced (a screenshot), or nothing when the pass adds none
    // to the scene target (the caller reads the target back). rasterMesh: what the scene pass draws.
    std::optional<ImageRGB> complete(const RayFrameInputs& in, const RasterMesh& rasterMesh, float sceneDiagonal,
                                     ScenePass& scenePass);

    // For the panel and --stats: the last frame's figures.
    double passMilliseconds() const { return passMs_; }  // CPU twin: wall; device: GPU timestamps
    size_t pixelsTraced() const { return pixels_; }
    double directProgress() const { return directProgress_; }  // share of the view given its direct light
    // --refine-spp: the still view's pixels picked to be sampled again, and the share of them done
    // (0 until every --spp sample is summed; 1 where nothing is refined: --refine-spp 0, --spp 1).
    size_t refinedPixels() const { return refine_.pixels(); }
    double refineProgress() const { return refine_.applies(uint32_t(samples_.size())) ? refine_.progress() : 1.0; }
    bool onGpu() const { return onGpu_; }
    // --spp: the samples of this still view summed so far (0..N), and N.
    uint32_t samplesSummed() const { return summed_; }
    uint32_t samplesPerPixel() const { return uint32_t(samples_.size()); }
    const SubpixelSum* sum() const { return sum_.get(); }

private:
    TraceOptions traceOptions() const;
    // The still view's sampling before a frame's plan: a changed image starts again at sample 0; a
    // whole sample in the target is summed (at the start of the frame's work) and the next begins.
    void advanceSample(const RayFrameInputs& in, bool directNow, bool cameraMoved, VkExtent2D extent, RayFrame& out);
    // A plain frame (the scene pass only): drawn, unless every sample of the still view is summed.
    RayFrame plainFrame(RayFrame out);
    void recordPendingSum(VkCommandBuffer cmd, ScenePass& scenePass);
    // Whether the still view, every sample summed in direct mode, is refined (not yet, or done).
    bool refining(bool directNow) const;
    // A frame's share of the refinement: its pixels picked from the sum (read back) first.
    void advanceRefinement(const RayFrameInputs& in, ScenePass& scenePass, FrameStages& stages);
    // The sum's least and greatest samples read back (count: the samples summed).
    SampleRange readRange(ScenePass& scenePass, uint32_t count);
    // The CPU twin that samples refined pixels: the frames' own, or one of its own beside the device's.
    const WhittedTracer& refineTracer();
    // The screenshot with --spp N: the sum so far and the samples it lacks, by luz render's own loop.
    ImageRGB completeSamples(const RayFrameInputs& in, const RasterMesh& rasterMesh, float sceneDiagonal,
                             ScenePass& scenePass, bool traced);
    const std::vector<glm::vec3>& corners(bool direct, const PatchMesh& shown, const TraceRadianceFn& radiance);
    void makeTraceScene(bool direct, const PatchMesh& shown, std::span<const float> emissionScale,
                        const TraceRadianceFn& radiance);

    vk::Context& context_;
    const Scene& scene_;
    const RenderOptions& options_;
    bool onGpu_ = false;
    glm::vec3 sky_{0.0f};
    std::optional<TraceScene> traceScene_;  // made on first use; its radiance follows the mode
    std::optional<std::vector<glm::vec3>> cornersPatch_, cornersDirect_;  // corners()'s, this solution's
    bool traceHasSpecular_ = false;
    std::unique_ptr<GpuWhittedTracer> gpuTracer_;
    std::unique_ptr<WhittedTracer> cpuTracer_;
    std::unique_ptr<WhittedTracer> refineTracer_;  // beside the device pass: the refinement's
    std::unique_ptr<DeviceRayPass> deviceRays_;  // the device pass
    std::unique_ptr<DeviceRayPass> hostTrees_;   // the CPU twin's trees into the target (host-fed)
    HostRayPass hostRays_;
    std::vector<uint32_t> hostPixels_;
    std::vector<glm::vec4> hostRadiance_;
    std::unique_ptr<GouraudRaster> screenshotRaster_;  // complete() on the CPU twin: luz render's raster
    bool solutionStale_ = true;
    bool directShown_ = false;       // the trace scene holds the indirect part, the tracers shade direct light
    bool radianceChanged_ = false;   // since the last prepare that ran
    glm::mat4 lastClip_{0.0f};       // the camera the last prepare that ran saw
    bool passViewChanged_ = true;    // a new view or solution since the device or host pass last ran
    bool passComplete_ = false;      // the scene target holds the pass's whole composite ...
    bool passCompleteAllPixels_ = false;  // ... for this allPixels mode
    bool deviceTargetCurrent_ = false;    // the target holds the device pass's allPixels composite of this view
    bool hostTargetCurrent_ = false;      // the target holds this view's raster and the host trees given
    double passMs_ = 0.0, directProgress_ = 0.0;
    size_t pixels_ = 0;
    // --spp N (N > 1): the still view's subpixel samples.
    std::vector<PixelSample> samples_;
    std::unique_ptr<SubpixelSum> sum_;
    uint32_t sample_ = 0;       // the sample the scene target is drawn and traced at
    uint32_t summed_ = 0;       // samples in the sum (0..N): 0, 1, .. sample_ (+1 once it is summed)
    bool targetWhole_ = false;  // the target holds sample_ whole (every tree it shows traced)
    bool sumPending_ = false, sumFirst_ = false;  // the target to be summed at the start of the frame's work
    bool sumStale_ = true;      // the sum's image changed: solution, mesh, emitters or targets
    bool sumReflections_ = false, sumDirect_ = false, sumWireframe_ = false;  // what the sum's image shows
    StillRefinement refine_;    // --refine-spp at rest, once all N samples are summed
};

}  // namespace luz::view
