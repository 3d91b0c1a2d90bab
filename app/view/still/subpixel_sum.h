// luz view's antialiasing while the camera rests (--spp N, docs/view.md): the running sum of the
// view's whole subpixel samples (render/raster/subpixel.h), each added once the scene target holds
// it complete, so that after k samples the window shows sum / k and after N exactly luz render's
// --spp N image (render/antialiased_image: the same samples, added in the same order, in float,
// then scaled by 1 / N). Beside the sum, each pixel's least and greatest sample per channel, from
// which the view at rest picks the pixels it samples again (view/still/still_refinement.h).
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

#include "render/image.h"
#include "vk/compute.h"
#include "vk/image.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class ScenePass;

class SubpixelSum {
public:
    SubpixelSum(vk::Context& context, VkExtent2D extent);
    void resize(VkExtent2D extent);  // no frame may be in flight; the sum starts again
    // The scene target was made again (its view may even reuse the old handle): the set is made
    // anew at the next add, and the sum starts again.
    void targetsRecreated() { setFor_ = setScene_ = VK_NULL_HANDLE, started_ = false; }

    // Records: the scene target (SHADER_READ_ONLY_OPTIMAL before and after, holding one whole
    // sample) added into the sum, which it starts when `first`. The sum ends in
    // SHADER_READ_ONLY_OPTIMAL for the present pass and readbacks.
    void recordAdd(VkCommandBuffer cmd, ScenePass& scenePass, bool first);

    // Its contents replaced by `image` times `count` (the refined still view, shown as sum / count);
    // submits and waits. The least and greatest samples stay.
    void replace(const ImageRGB& image, uint32_t count);

    VkImage image() const { return sum_.handle(); }
    VkImageView view() const { return sum_.view(); }
    // The least and greatest sample per pixel and channel (rgb; SHADER_READ_ONLY_OPTIMAL like the sum).
    VkImage loImage() const { return lo_.handle(); }
    VkImage hiImage() const { return hi_.handle(); }
    bool started() const { return started_; }  // a sum was recorded since the last resize

private:
    vk::Context& context_;
    VkExtent2D extent_{};
    vk::ComputeKernel kernel_;
    vk::Image sum_, lo_, hi_;
    VkImageView setFor_ = VK_NULL_HANDLE, setScene_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    bool started_ = false;
};

}  // namespace luz::view
