// Move-only owner of a 2D VkImage, its memory and one view (colour or depth attachments).
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

namespace luz::vk {

class Context;

class Image {
public:
    Image() = default;
    Image(const Context& context, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
          VkImageAspectFlags aspect, uint32_t layers = 1);
    ~Image();
    Image(Image&& other) noexcept;
    Image& operator=(Image&& other) noexcept;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;

    VkImage handle() const { return image_; }
    VkImageView view() const { return view_; }
    VkFormat format() const { return format_; }
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

private:
    void release();
    const Context* context_ = nullptr;  // for device-memory accounting
    VkDeviceSize allocated_ = 0;
    VkDevice device_ = VK_NULL_HANDLE;
    VkImage image_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    uint32_t width_ = 0, height_ = 0;
};

// A full-image pipeline barrier for one layout transition (synchronization2-free, Vulkan 1.2).
void transitionImage(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                     VkImageLayout to, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                     VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

}  // namespace luz::vk
