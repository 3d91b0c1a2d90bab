// A single-subpass render pass with one colour and one depth attachment, both cleared, as every
// offscreen pass of luz uses (Gouraud image, hemicube item buffer, raster-rate probe). Callers
// state where the colour goes next (its final layout) and the external dependencies.
#pragma once

#include <span>

#include "vk/handle.h"

namespace luz::vk {

struct ColorDepthPassDesc {
    VkFormat colorFormat = VK_FORMAT_UNDEFINED;
    VkImageLayout colorFinalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
    std::span<const VkSubpassDependency> dependencies;
};

RenderPass makeColorDepthRenderPass(VkDevice device, const ColorDepthPassDesc& desc);

// A framebuffer over the colour and depth views of such a pass.
Framebuffer makeFramebuffer(VkDevice device, VkRenderPass pass, VkImageView color, VkImageView depth, uint32_t width,
                            uint32_t height);

}  // namespace luz::vk
