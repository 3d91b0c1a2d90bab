// A compute kernel: one pipeline whose bindings are storage buffers (set 0, binding k), or storage
// images where its image mask says so, a push-constant block, and descriptor sets made on demand
// from its own pool. Enough for every solver, reduction and image pass luz runs; no descriptor
// indexing (lavapipe lacks it).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <span>

#include "vk/buffer.h"
#include "vk/handle.h"

namespace luz::vk {

class Context;

// What a descriptor set binds at one binding: a whole storage buffer, or a storage image's view
// (in VK_IMAGE_LAYOUT_GENERAL when the kernel runs).
struct KernelBinding {
    KernelBinding(const Buffer* b) : buffer(b) {}
    KernelBinding(VkImageView v) : image(v) {}
    const Buffer* buffer = nullptr;
    VkImageView image = VK_NULL_HANDLE;
};

class ComputeKernel {
public:
    // spirv: an embedded array from shaders/CMakeLists.txt (converts to the span). Bit k of
    // storageImages makes binding k a storage image. specialization[k] is the value of the
    // shader's `constant_id = k` (32-bit: a bool or a uint; empty: the shader's defaults), fixed
    // when the pipeline is made, so the driver compiles only the code those values can reach.
    ComputeKernel(const Context& context, std::span<const uint32_t> spirv, uint32_t bindings, uint32_t pushConstantBytes,
                  uint32_t maxSets = 8, uint32_t storageImages = 0, std::span<const uint32_t> specialization = {});

    // A descriptor set binding bindings[k] at binding k (a buffer where the kernel has one, an
    // image view where it has a storage image).
    VkDescriptorSet makeSet(std::initializer_list<KernelBinding> bindings);
    // Returns every set made so far to the pool (maxSets of them at most live at once); none may be
    // in use by work still pending. For callers that dispatch again and again (one set per call).
    void resetSets();
    void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t groupsX, uint32_t groupsY = 1) const;
    // The group counts read on the device from `args` (a VkDispatchIndirectCommand at offset; the
    // buffer made with VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT): work sized by an earlier dispatch.
    void dispatchIndirect(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, const Buffer& args,
                          VkDeviceSize offset = 0) const;

private:
    VkDevice device_;
    uint32_t bindings_, pushBytes_, storageImages_;
    DescriptorSetLayout setLayout_;
    DescriptorPool pool_;
    PipelineLayout layout_;
    Pipeline pipeline_;
};

// Makes compute writes visible to later compute reads and transfers (one global barrier).
void computeBarrier(VkCommandBuffer cmd);
// One buffer's writes in srcStage (srcAccess) made visible to dstStage (dstAccess), whole size.
void bufferBarrier(VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);
// Makes compute writes visible to the host (a mapped buffer read after the submission's fence).
void computeToHostBarrier(VkCommandBuffer cmd);

// A device buffer holding `bytes` of data (uploaded through a staging buffer when the device
// memory is not host-visible), usable as a storage buffer and transfer source/destination.
Buffer deviceBufferWith(Context& context, const void* data, VkDeviceSize bytes);
// A device storage buffer of `bytes`, zero-filled.
Buffer deviceBuffer(Context& context, VkDeviceSize bytes);
// Copies a device buffer's first `bytes` back into host memory (one bounded submission).
void readBack(Context& context, const Buffer& buffer, void* out, VkDeviceSize bytes);

}  // namespace luz::vk
