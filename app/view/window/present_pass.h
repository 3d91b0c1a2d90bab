// luz view's present pass: one full-screen triangle that tone-maps the scene target into the
// swapchain image (exposure, clamp, sRGB: the same mapping as the PNG of luz render), inside the
// swapchain's render pass so the overlay draws on top in the same pass.
#pragma once

#include <vulkan/vulkan.h>

#include "vk/handle.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class PresentPass {
public:
    PresentPass(vk::Context& context, VkRenderPass swapchainPass, bool swapchainEncodesSrgb);
    // Points the pass at the scene target's colour view (after every resize of it).
    void setSource(VkImageView sceneColor);
    // Inside the swapchain render pass: sets viewport and scissor to extent and draws.
    void record(VkCommandBuffer cmd, VkExtent2D extent, float exposure);

private:
    VkDevice device_;
    bool encodeSrgb_;
    vk::DescriptorSetLayout setLayout_;
    vk::DescriptorPool pool_;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    vk::PipelineLayout layout_;
    vk::Pipeline pipeline_;
};

}  // namespace luz::view
