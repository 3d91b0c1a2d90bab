// Move-only owner of a VkBuffer and its memory (one allocation per buffer: luz allocates few,
// large buffers). Host-visible buffers stay mapped.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>

#include <vulkan/vulkan.h>

namespace luz::vk {

class Context;

class Buffer {
public:
    Buffer() = default;
    Buffer(const Context& context, VkDeviceSize size, VkBufferUsageFlags usage, VkMemoryPropertyFlags memory);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    // A host-visible, coherent buffer (staging, readback, small uniforms).
    static Buffer hostVisible(const Context& context, VkDeviceSize size, VkBufferUsageFlags usage);

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; }

    template <typename T>
    void upload(std::span<const T> data, VkDeviceSize offset = 0) {
        std::memcpy(static_cast<char*>(mapped_) + offset, data.data(), data.size_bytes());
    }

private:
    void release();
    const Context* context_ = nullptr;  // for device-memory accounting
    VkDeviceSize allocated_ = 0;
    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
};

}  // namespace luz::vk
