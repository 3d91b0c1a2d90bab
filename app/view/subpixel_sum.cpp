// luz view's sum of a still view's subpixel samples (see subpixel_sum.h).
#include "view/subpixel_sum.h"

#include "spirv/view_sample_sum_comp.h"
#include "view/scene_pass.h"
#include "vk/context.h"

namespace luz::view {
namespace {

struct SumPush {
    uint32_t width, height, first;
};

}  // namespace

SubpixelSum::SubpixelSum(vk::Context& context, VkExtent2D extent)
    : context_(context), kernel_(context, spirv_view_sample_sum_comp, 2, sizeof(SumPush), 1, 0b11u) {
    resize(extent);
}

void SubpixelSum::resize(VkExtent2D extent) {
    extent_ = extent;
    sum_ = vk::Image(context_, extent.width, extent.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                     VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                     VK_IMAGE_ASPECT_COLOR_BIT);
    setFor_ = setScene_ = VK_NULL_HANDLE;
    started_ = false;
}

void SubpixelSum::recordAdd(VkCommandBuffer cmd, ScenePass& scenePass, bool first) {
    if (scenePass.extent().width != extent_.width || scenePass.extent().height != extent_.height) resize(scenePass.extent());
    if (setFor_ != sum_.view() || setScene_ != scenePass.colorView()) {
        kernel_.resetSets();
        set_ = kernel_.makeSet({scenePass.colorView(), sum_.view()});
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
    vk::transitionImage(cmd, sum_.handle(), VK_IMAGE_ASPECT_COLOR_BIT,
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
    vk::transitionImage(cmd, sum_.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_WRITE_BIT, kAfter, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
    started_ = true;
}

}  // namespace luz::view
