// luz view's reflection pass kept on the device: the specular pixels listed from the scene pass's
// own visibility buffer (shaders/view_rays.comp), their ray trees traced from that list by the GPU
// Whitted tracer (raytrace/whitted_gpu, Whitted 1980), and written into the scene target
// (shaders/view_ray_composite.comp), all recorded into the frame's command buffer. The host path
// it replaces (render/composite_gpu: read back the image and the visibility buffer, list on the
// host, composite on the host, upload the image) moved 4 x 14.7 MB per frame at 1280 x 720 and
// cost more than the trace itself (docs/view.md).
#pragma once

#include <cstdint>
#include <span>

#include "raytrace/trace_scene.h"
#include "raytrace/whitted_gpu.h"
#include "scene/scene.h"
#include "shared/view_rays.h"
#include "vk/buffer.h"
#include "vk/compute.h"
#include "vk/handle.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class DeviceRayPass {
public:
    // The GPU time a frame's trace aims at (the stride adapts to it): with the 10 fps goal of a
    // 100 ms frame, what the raster, tone map and present leave on lavapipe (docs/view.md).
    static constexpr double kBudgetMilliseconds = 40.0;
    static constexpr uint32_t kMaxStride = 4;  // at most 1/16 of the pixels' trees traced anew per frame
    // With allPixels (--direct pixel at rest) every visible pixel wants a tree, some 20 times the
    // specular ones of mirror_glass: down to 1/256 of them a frame keeps the budget on lavapipe.
    static constexpr uint32_t kMaxAllPixelsStride = 16;

    // scene: the trace scene the tracer was built from (its triangles' materials say which are specular).
    // hostFed: the CPU twin's trees are written by recordHostTrees (its list and results in host memory).
    DeviceRayPass(vk::Context& context, const TraceScene& scene, bool hostFed = false);

    // Records the pass for a width x height frame. visibility: the scene pass's visibility buffer
    // (VisibilitySample per pixel), written by transfers before this; colorImage/colorView: the
    // scene target, in SHADER_READ_ONLY_OPTIMAL before and after (with STORAGE usage).
    // viewChanged: a new camera or solution since the last call (every cached tree is stale).
    // complete: trace every specular pixel not yet traced for this view (a screenshot), whatever
    // the budget. allPixels: every visible pixel is traced, not only the specular ones (the
    // tracer's --direct pixel trees, while the camera rests); a diffuse pixel shows the Gouraud
    // radiosity until its own tree is traced. onlyNew (at rest, allPixels, the same view as the
    // last call, and the scene target not drawn since): only this frame's trees are written into
    // the target, which holds the others. sample: the subpixel sample the visibility buffer was
    // drawn at (its primary rays and random numbers, as luz render's). No frame may be in flight
    // (the buffers and sets are reused).
    void record(VkCommandBuffer cmd, GpuWhittedTracer& tracer, const vk::Buffer& visibility, VkImage colorImage,
                VkImageView colorView, uint32_t width, uint32_t height, const Camera& camera, bool viewChanged,
                bool complete = false, bool allPixels = false, bool onlyNew = false, PixelSample sample = {});
    // The CPU twin's trees (view/rays/host_ray_pass), traced on the host: pixel y * width + x gets
    // radiance[k] in the scene target (SHADER_READ_ONLY_OPTIMAL before and after), the rest of the
    // target kept, by the composite step's onlyListed mode: what replaced reading the target back,
    // compositing on the host and uploading the image (docs/view.md). hostFed only.
    void recordHostTrees(VkCommandBuffer cmd, const vk::Buffer& visibility, VkImage colorImage, VkImageView colorView,
                         uint32_t width, uint32_t height, std::span<const uint32_t> pixels,
                         std::span<const glm::vec4> radiance);
    // After the recorded frame's fence: its GPU time for the pass (negative: unknown) sets the
    // next frames' stride. Returns the pixels it traced.
    uint32_t finished(double gpuMilliseconds);
    // Of the pixels the last frame wanted traced (the specular ones; all with allPixels), the share
    // traced for this view (0..1): 1 once the view is complete (or shows none).
    double progress() const;
    uint32_t stride() const { return stride_; }
    // The scene target and visibility buffer were made again (a new handle may equal an old one):
    // the sets and buffers are made anew at the next record.
    void targetsRecreated() { setVisibility_ = VK_NULL_HANDLE, setColor_ = VK_NULL_HANDLE; }
    // A fixed stride (1..kMaxStride; 0: from the budget, the default).
    void fixStride(uint32_t stride) { fixedStride_ = stride, stride_ = stride ? stride : stride_, phase_ = 0; }

private:
    void prepare(const vk::Buffer& visibility, VkImageView colorView, uint32_t width, uint32_t height);
    void recordComposite(VkCommandBuffer cmd, VkImage colorImage, const shared::ViewRayPush& push);
    bool hostFed_ = false;

    vk::Context& context_;
    uint32_t triangleCount_ = 0;
    vk::ComputeKernel steps_, composite_;
    VkDescriptorSet stepSet_ = VK_NULL_HANDLE, compositeSet_ = VK_NULL_HANDLE;
    vk::Buffer specular_, list_, traced_, cache_, count_, shown_;
    // What the sets were made for: made again only when the targets change (a resize).
    VkBuffer setVisibility_ = VK_NULL_HANDLE;
    VkImageView setColor_ = VK_NULL_HANDLE;
    uint32_t width_ = 0, height_ = 0;
    uint32_t stride_ = 1, phase_ = 0, epoch_ = 1, fixedStride_ = 0;
    bool allPixels_ = false;        // the last recorded frame's
    bool onlyListed_ = false;       // ... selected its phase only (onlyNew)
    uint32_t shownCount_ = 0;       // pixels shown (traced kind) in the last frame that listed them all
    double perTreeMs_ = 0.0;        // GPU time per traced pixel, smoothed (0: not measured yet)
    uint64_t tracedInEpoch_ = 0;    // pixels traced since the epoch began
};

}  // namespace luz::view
