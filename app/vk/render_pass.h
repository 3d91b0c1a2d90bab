// A single-subpass render pass with one colour and one depth attachment, both cleared, as every
// offscreen pass of luz uses (Gouraud image, hemicube item buffer, the window's scene pass,
// raster-rate probe). Callers state where the colour goes next (its final layout) and what touches
// the attachments outside the pass, before and after it; the pass's own side of both external
// dependencies is always the same (its colour and depth writes), so it is written here once.
#pragma once

#include "vk/handle.h"

namespace luz::vk {

struct ColorDepthPassDesc {
    VkFormat colorFormat = VK_FORMAT_UNDEFINED;
    VkImageLayout colorFinalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
    // An optional second colour attachment (attachment 2, colour location 1), e.g. the Gouraud
    // pass's visibility buffer; same final layout as the first.
    VkFormat secondColorFormat = VK_FORMAT_UNDEFINED;
    // before: the work the pass waits for (its stages and accesses, e.g. the previous frame's
    // copy); after: the work that waits for the pass (e.g. a readback copy). Both empty: none.
    struct External {
        VkPipelineStageFlags stages = 0;
        VkAccessFlags access = 0;
    };
    External before, after;
};

RenderPass makeColorDepthRenderPass(VkDevice device, const ColorDepthPassDesc& desc);

// A framebuffer over the colour and depth views of such a pass (and the second colour, if any).
Framebuffer makeFramebuffer(VkDevice device, VkRenderPass pass, VkImageView color, VkImageView depth, uint32_t width,
                            uint32_t height, VkImageView secondColor = VK_NULL_HANDLE);

}  // namespace luz::vk
