// luz view's sum of a still view's subpixel samples (see subpixel_sum.h).
#include "view/still/subpixel_sum.h"

#include <vector>

#include "spirv/view_sample_sum_comp.h"
#include "view/scene_pass.h"
#include "vk/buffer.h"
#include "vk/context.h"

namespace luz::view {
namespace {

struct SumPush {
    uint32_t width, height, first;
};

}  // namespace

SubpixelSum::SubpixelSum(vk::Context& context, VkExtent2D extent)
    : context_(context), kernel_(context, spirv_view_sample_sum_comp, 4, sizeof(SumPush), 1, 0b1111u) {
    resize(extent);
}

void SubpixelSum::resize(VkExtent2D extent) {
    extent_ = extent;
    constexpr VkImageUsageFlags kUsage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                         VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    sum_ = vk::Image(context_, extent.width, extent.height, VK_FORMAT_R32G32B32A32_SFLOAT, kUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    lo_ = vk::Image(context_, extent.width, extent.height, VK_FORMAT_R32G32B32A32_SFLOAT, kUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    hi_ = vk::Image(context_, extent.width, extent.height, VK_FORMAT_R32G32B32A32_SFLOAT, kUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    setFor_ = setScene_ = VK_NULL_HANDLE;
    started_ = false;
}

void SubpixelSum::recordAdd(VkCommandBuffer cmd, ScenePass& scenePass, bool first) {
    if (scenePass.extent().width != extent_.width || scenePass.extent().height != extent_.height) resize(scenePass.extent());
    if (setFor_ != sum_.view() || setScene_ != scenePass.colorView()) {
        kernel_.resetSets();
        set_ = kernel_.makeSet({scenePass.colorView(), sum_.view(), lo_.view(), hi_.view()});
        setFor_ = sum_.view(), setScene_ = scenePass.colorView();
    }
    // Before: the scene target's raster or composite, and the last frame's present (or a
    // readback) of the sum; a sum not started has no contents worth keeping.
    constexpr VkPipelineStageFlags kBefore = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                                             VK_PIPELINE_STAGE_TRANSFER_BIT;
    constexpr VkAccessFlags kWrites = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vk::transitionImage(cmd, scenePass.colorImage(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                        VK_IMAGE_LAYOUT_GENERAL, kBefore, kWrites, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT);
    for (VkImage image : {sum_.handle(), lo_.handle(), hi_.handle()})
        vk::transitionImage(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT,
                            started_ ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL : VK_IMAGE_LAYOUT_UNDEFINED,
                            VK_IMAGE_LAYOUT_GENERAL, kBefore, started_ ? VkAccessFlags(VK_ACCESS_SHADER_WRITE_BIT) : 0,
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    const SumPush push{extent_.width, extent_.height, first || !started_ ? 1u : 0u};
    kernel_.dispatch(cmd, set_, &push, (extent_.width + 7) / 8, (extent_.height + 7) / 8);
    constexpr VkPipelineStageFlags kAfter = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                                            VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    vk::transitionImage(cmd, scenePass.colorImage(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, kAfter,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_SHADER_WRITE_BIT);
    for (VkImage image : {sum_.handle(), lo_.handle(), hi_.handle()})
        vk::transitionImage(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL,
                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            VK_ACCESS_SHADER_WRITE_BIT, kAfter, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
    started_ = true;
}

void SubpixelSum::replace(const ImageRGB& image, uint32_t count) {
    if (image.width != extent_.width || image.height != extent_.height || !started_) return;
    const size_t pixels = size_t(image.width) * image.height;
    std::vector<float> texels(4 * pixels);
    for (size_t p = 0; p < pixels; ++p) {
        for (size_t c = 0; c < 3; ++c) texels[4 * p + c] = image.rgb[3 * p + c] * float(count);
        texels[4 * p + 3] = !image.emitterMask.empty() && image.emitterMask[p] ? 1.0f : 0.0f;
    }
    vk::Buffer staging = vk::Buffer::hostVisible(context_, texels.size() * sizeof(float), VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    staging.upload(std::span<const float>(texels));
    context_.submitAndWait("view refined still image upload", [&](VkCommandBuffer cmd) {
        // After: the frames' reads of the sum (present, readbacks), all waited for by the caller.
        vk::transitionImage(cmd, sum_.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0,
                            VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {image.width, image.height, 1};
        vkCmdCopyBufferToImage(cmd, staging.handle(), sum_.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        vk::transitionImage(cmd, sum_.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                            VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
    });
}

}  // namespace luz::view
