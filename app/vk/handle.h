// Move-only owner of one device-level Vulkan handle (pipeline, layout, render pass, module...):
// the destroy function is part of the type, so nobody writes teardown lists by hand.
#pragma once

#include <utility>

#include <vulkan/vulkan.h>

namespace luz::vk {

template <typename T, void (*Destroy)(VkDevice, T, const VkAllocationCallbacks*)>
class Handle {
public:
    Handle() = default;
    Handle(VkDevice device, T handle) : device_(device), handle_(handle) {}
    ~Handle() { reset(); }
    Handle(Handle&& o) noexcept : device_(o.device_), handle_(std::exchange(o.handle_, VK_NULL_HANDLE)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            device_ = o.device_;
            handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
        }
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;

    T get() const { return handle_; }
    operator T() const { return handle_; }
    void reset() {
        if (handle_) Destroy(device_, handle_, nullptr);
        handle_ = VK_NULL_HANDLE;
    }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    T handle_ = VK_NULL_HANDLE;
};

using ShaderModule = Handle<VkShaderModule, vkDestroyShaderModule>;
using Pipeline = Handle<VkPipeline, vkDestroyPipeline>;
using PipelineLayout = Handle<VkPipelineLayout, vkDestroyPipelineLayout>;
using RenderPass = Handle<VkRenderPass, vkDestroyRenderPass>;
using Framebuffer = Handle<VkFramebuffer, vkDestroyFramebuffer>;
using QueryPool = Handle<VkQueryPool, vkDestroyQueryPool>;
using DescriptorSetLayout = Handle<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using DescriptorPool = Handle<VkDescriptorPool, vkDestroyDescriptorPool>;

// A shader module from SPIR-V embedded at build time (shaders/CMakeLists.txt).
template <size_t N>
ShaderModule makeShaderModule(VkDevice device, const uint32_t (&code)[N]);
ShaderModule makeShaderModule(VkDevice device, const uint32_t* code, size_t words);

template <size_t N>
ShaderModule makeShaderModule(VkDevice device, const uint32_t (&code)[N]) {
    return makeShaderModule(device, code, N);
}

}  // namespace luz::vk
