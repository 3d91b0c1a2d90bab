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
    // An optional second colour attachment (attachment 2, colour location 1), e.g. the Gouraud
    // pass's visibility buffer; same final layout as the first.
    VkFormat secondColorFormat = VK_FORMAT_UNDEFINED;
    std::span<const VkSubpassDependency> dependencies;
};

RenderPass makeColorDepthRenderPass(VkDevice device, const ColorDepthPassDesc& desc);

// A framebuffer over the colour and depth views of such a pass (and the second colour, if any).
Framebuffer makeFramebuffer(VkDevice device, VkRenderPass pass, VkImageView color, VkImageView depth, uint32_t width,
                            uint32_t height, VkImageView secondColor = VK_NULL_HANDLE);

}  // namespace luz::vk
