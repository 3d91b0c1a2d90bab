// The window's swapchain: images, views, the present render pass (the tone-mapped image, then the
// overlay, into a swapchain image) and its framebuffers; recreated on resize or when presentation
// reports it out of date. FIFO with vsync, else IMMEDIATE (or MAILBOX where that is all there is).
#pragma once

#include <cstdint>
#include <vector>

#include "vk/handle.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

using Semaphore = vk::Handle<VkSemaphore, vkDestroySemaphore>;
using ImageView = vk::Handle<VkImageView, vkDestroyImageView>;

class Swapchain {
public:
    // extent: the window's framebuffer size (used where the surface leaves it to us).
    Swapchain(vk::Context& context, VkSurfaceKHR surface, VkExtent2D extent, bool vsync);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Call only with no frame in flight (every submission of luz view waits on its fence).
    void recreate(VkExtent2D extent);

    // Acquires the next image with the context's finite timeout, signalling `acquired`. False when
    // the swapchain is out of date (recreate, then try again).
    bool acquire(VkSemaphore acquired, uint32_t* index);
    // Presents image `index` after its renderFinished semaphore; false when out of date or
    // suboptimal (recreate before the next frame).
    bool present(uint32_t index);

    VkExtent2D extent() const { return extent_; }
    VkFormat format() const { return format_; }
    bool srgbFormat() const { return srgb_; }  // the hardware encodes sRGB on write
    uint32_t imageCount() const { return uint32_t(images_.size()); }
    uint32_t minImageCount() const { return minImageCount_; }
    VkPresentModeKHR presentMode() const { return presentMode_; }
    VkRenderPass renderPass() const { return renderPass_; }
    VkFramebuffer framebuffer(uint32_t index) const { return framebuffers_[index]; }
    VkSemaphore renderFinished(uint32_t index) const { return renderFinished_[index]; }
    uint32_t recreations() const { return recreations_; }

private:
    void create(VkExtent2D extent, VkSwapchainKHR old);
    void drainPresents();

    vk::Context& context_;
    VkSurfaceKHR surface_;
    bool vsync_;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    bool srgb_ = false;
    VkExtent2D extent_{};
    uint32_t minImageCount_ = 2;
    VkPresentModeKHR presentMode_ = VK_PRESENT_MODE_FIFO_KHR;
    std::vector<VkImage> images_;
    std::vector<ImageView> views_;
    std::vector<vk::Framebuffer> framebuffers_;
    // One per image: a semaphore is signalled again only after that image came back from
    // presentation (it was acquired), so no signal can overtake the present's pending wait.
    std::vector<Semaphore> renderFinished_;
    vk::RenderPass renderPass_;
    uint32_t recreations_ = 0;
};

Semaphore makeSemaphore(VkDevice device);

}  // namespace luz::view
