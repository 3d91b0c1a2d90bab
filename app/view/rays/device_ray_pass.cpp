// luz view's device-resident reflection pass (see device_ray_pass.h).
#include "view/rays/device_ray_pass.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/strings.h"
#include "shared/view_rays.h"
#include "spirv/view_ray_composite_comp.h"
#include "spirv/view_rays_comp.h"
#include "vk/context.h"
#include "vk/image.h"

namespace luz::view {
namespace {

// Compute writes (and the count's transfer clear) before compute reads, indirect reads and the
// next writes: one global barrier between the steps.
void stepBarrier(VkCommandBuffer cmd) {
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
}

}  // namespace

DeviceRayPass::DeviceRayPass(vk::Context& context, const TraceScene& scene, bool hostFed)
    : hostFed_(hostFed),
      context_(context),
      triangleCount_(scene.size()),
      steps_(context, spirv_view_rays_comp, shared::kViewRayBindings, sizeof(shared::ViewRayPush), 2),
      // The composite's set: the scene target (a storage image) at binding 0, the steps' buffers after it.
      composite_(context, spirv_view_ray_composite_comp, shared::kViewRayBindings + 1, sizeof(shared::ViewRayPush), 1,
                 1u << shared::kViewCompositeBindingImage) {
    std::vector<uint32_t> specular(triangleCount_);
    for (uint32_t t = 0; t < triangleCount_; ++t) specular[t] = scene.materials[scene.triangleMaterial[t]].specular() ? 1u : 0u;
    specular_ = vk::deviceBufferWith(context, specular.data(), specular.size() * sizeof(uint32_t));
    count_ = vk::Buffer::hostVisible(context, sizeof(shared::ViewRayCount),
                                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                                         VK_BUFFER_USAGE_TRANSFER_DST_BIT);
}

void DeviceRayPass::prepare(const vk::Buffer& visibility, VkImageView colorView, uint32_t width, uint32_t height) {
    if (visibility.handle() == setVisibility_ && colorView == setColor_ && width == width_ && height == height_) return;
    const VkDeviceSize pixels = VkDeviceSize(width) * height;
    // Every pixel may be listed; the padding fills at most one more group. A new cache is all
    // zeros: no tree traced (epoch 0 is never current).
    const VkDeviceSize listBytes = (pixels + shared::kViewRayGroupSize) * sizeof(uint32_t);
    const VkDeviceSize tracedBytes = (pixels + shared::kViewRayGroupSize) * sizeof(glm::vec4);
    list_ = hostFed_ ? vk::Buffer::hostVisible(context_, listBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT)
                     : vk::deviceBuffer(context_, listBytes);
    traced_ = hostFed_ ? vk::Buffer::hostVisible(context_, tracedBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT)
                       : vk::deviceBuffer(context_, tracedBytes);
    cache_ = vk::deviceBuffer(context_, pixels * sizeof(glm::vec4));
    shown_ = vk::deviceBuffer(context_, pixels * sizeof(uint32_t));
    steps_.resetSets();
    stepSet_ = steps_.makeSet({&visibility, &specular_, &list_, &count_, &cache_, &traced_, &shown_});
    composite_.resetSets();
    compositeSet_ = composite_.makeSet({colorView, &visibility, &specular_, &list_, &count_, &cache_, &traced_, &shown_});
    setVisibility_ = visibility.handle(), setColor_ = colorView, width_ = width, height_ = height;
    epoch_ = 1, phase_ = 0;
}

void DeviceRayPass::record(VkCommandBuffer cmd, GpuWhittedTracer& tracer, const vk::Buffer& visibility, VkImage colorImage,
                           VkImageView colorView, uint32_t width, uint32_t height, const Camera& camera, bool viewChanged,
                           bool complete, bool allPixels, bool onlyNew, PixelSample sample) {
    prepare(visibility, colorView, width, height);
    if (viewChanged) epoch_ = epoch_ + 1 < (1u << 24) ? epoch_ + 1 : 1u, tracedInEpoch_ = 0;  // exact as a float below 2^24
    // A switch to every pixel starts at the sparsest pattern (a diffuse tree costs what it costs
    // before any frame measured it: one full trace of 1280 x 720 took 2.9 s on lavapipe), then the
    // budget sets the stride; the switch back keeps the specular pixels' limit.
    if (allPixels != allPixels_ && !fixedStride_) {
        stride_ = allPixels ? kMaxAllPixelsStride : std::min(stride_, kMaxStride);
        phase_ = 0;
    }
    allPixels_ = allPixels;
    const uint32_t pixels = width * height;
    const uint32_t pixelGroups = (pixels + shared::kViewRayGroupSize * shared::kViewRayPixelsPerLane - 1) /
                                 (shared::kViewRayGroupSize * shared::kViewRayPixelsPerLane);
    const uint32_t stride = complete ? 1u : stride_;
    const uint32_t phase = complete ? 0u : phase_ % (stride * stride);
    shared::ViewRayPush push{shared::kViewRaySelect, pixels, triangleCount_, width, height, stride, phase, epoch_,
                             allPixels ? 1u : 0u, onlyNew && !viewChanged ? 1u : 0u, 0u, 0u};
    uint32_t selectGroups = pixelGroups;
    if (push.onlyListed) {
        push.cellsX = (width - phase % stride + stride - 1) / stride;
        push.cellCount = push.cellsX * ((height - phase / stride + stride - 1) / stride);
        selectGroups = (push.cellCount + shared::kViewRayGroupSize - 1) / shared::kViewRayGroupSize;
    }
    onlyListed_ = push.onlyListed != 0;
    if (!complete) phase_ = (phase_ + 1) % (stride * stride);
    // The previous frame's reads of the count, list and output (behind its fence on the host, and
    // here on the device) before this frame's writes.
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0, nullptr,
                         0, nullptr);
    vkCmdFillBuffer(cmd, count_.handle(), 0, VK_WHOLE_SIZE, 0u);
    stepBarrier(cmd);
    steps_.dispatch(cmd, stepSet_, &push, selectGroups);
    stepBarrier(cmd);
    push.mode = shared::kViewRayFinish;
    steps_.dispatch(cmd, stepSet_, &push, 1);
    stepBarrier(cmd);
    tracer.recordListed(cmd, visibility, list_, count_, traced_, width, height, camera, sample);
    stepBarrier(cmd);
    push.mode = shared::kViewRayScatter;
    steps_.dispatchIndirect(cmd, stepSet_, &push, count_);
    stepBarrier(cmd);
    recordComposite(cmd, colorImage, push);
}

void DeviceRayPass::recordHostTrees(VkCommandBuffer cmd, const vk::Buffer& visibility, VkImage colorImage,
                                    VkImageView colorView, uint32_t width, uint32_t height,
                                    std::span<const uint32_t> pixels, std::span<const glm::vec4> radiance) {
    if (!hostFed_ || pixels.size() != radiance.size() || pixels.size() > size_t(width) * height)
        throw Error(strf("view ray pass: %zu host trees (%zu radiances) for a %u x %u image%s", pixels.size(),
                         radiance.size(), width, height, hostFed_ ? "" : " on a pass not made host-fed"));
    prepare(visibility, colorView, width, height);
    // Host writes before the submission are visible to it; the last frame's reads are behind its fence.
    std::copy(pixels.begin(), pixels.end(), static_cast<uint32_t*>(list_.mapped()));
    std::copy(radiance.begin(), radiance.end(), static_cast<glm::vec4*>(traced_.mapped()));
    auto& count = *static_cast<shared::ViewRayCount*>(count_.mapped());
    const uint32_t n = uint32_t(pixels.size());
    count = shared::ViewRayCount{(n + shared::kViewRayGroupSize - 1) / shared::kViewRayGroupSize, 1u, 1u, n, 0u, 0u, 1u, 1u};
    shared::ViewRayPush push{};
    push.width = width, push.height = height, push.pixelCount = width * height, push.onlyListed = 1u;
    recordComposite(cmd, colorImage, push);
}

void DeviceRayPass::recordComposite(VkCommandBuffer cmd, VkImage colorImage, const shared::ViewRayPush& push) {
    // The scene target from sampled to storage for the composite, and back. Before it: this
    // frame's raster, or (onlyNew) the last frame's tone map and readback of the same target.
    vk::transitionImage(cmd, colorImage, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                        VK_IMAGE_LAYOUT_GENERAL,
                        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT |
                            VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    // The whole list of shown pixels, or (onlyNew) the tracer's list, whose dispatch covers it.
    composite_.dispatchIndirect(cmd, compositeSet_, &push, count_, push.onlyListed ? 0 : shared::kViewRayCompositeArgsOffset);
    vk::transitionImage(cmd, colorImage, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};  // finished() reads the count after the fence
    toHost.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
}

uint32_t DeviceRayPass::finished(double gpuMilliseconds) {
    const auto& count = *static_cast<const shared::ViewRayCount*>(count_.mapped());
    // A frame that selected its phase only did not count the pixels shown: the last full one did.
    if (!onlyListed_) shownCount_ = count.specular;
    tracedInEpoch_ += count.listed;  // each pixel once an epoch
    // The cost of a tree, smoothed over frames that traced enough of them for the pass's fixed
    // cost (the steps over every pixel) to be a small part of it; the first frame that traced any
    // gives the first estimate (a small window may never list more).
    constexpr uint32_t kMinSample = 64;
    if (gpuMilliseconds > 0.0 && count.listed > 0 && (count.listed >= kMinSample || perTreeMs_ == 0.0)) {
        const double perTree = gpuMilliseconds / count.listed;
        perTreeMs_ = perTreeMs_ > 0.0 ? 0.5 * (perTreeMs_ + perTree) : perTree;
    }
    // The stride whose share of the pixels still to trace fits the budget (its square divides the
    // work): at rest that is what this view lacks, so the pattern grows denser as it fills in and
    // the last pixels come in a few frames; moving, every frame is a new view (all of them). The
    // phase runs on across a change: the cells it passed are traced already.
    if (!fixedStride_ && perTreeMs_ > 0.0) {
        const double pending = allPixels_ ? double(shownCount_ > tracedInEpoch_ ? shownCount_ - tracedInEpoch_ : 0)
                                          : double(shownCount_);
        const double side = std::ceil(std::sqrt(perTreeMs_ * pending / kBudgetMilliseconds));
        stride_ = uint32_t(std::clamp(side, 1.0, double(allPixels_ ? kMaxAllPixelsStride : kMaxStride)));
    }
    return count.listed;
}

double DeviceRayPass::progress() const {
    return shownCount_ ? std::min(1.0, double(tracedInEpoch_) / double(shownCount_)) : 1.0;  // none to show: whole
}

}  // namespace luz::view
