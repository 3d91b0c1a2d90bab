// Compute kernels over storage buffers, and buffer upload/readback.
#include "vk/compute.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/strings.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/pipeline_layout.h"

namespace luz::vk {

ComputeKernel::ComputeKernel(const Context& context, std::span<const uint32_t> spirv, uint32_t bindings,
                             uint32_t pushConstantBytes, uint32_t maxSets, uint32_t storageImages,
                             std::span<const uint32_t> specialization)
    : device_(context.device()), bindings_(bindings), pushBytes_(pushConstantBytes), storageImages_(storageImages) {
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    uint32_t images = 0;
    for (uint32_t k = 0; k < bindings; ++k) {
        const bool image = (storageImages >> k) & 1u;
        images += image;
        b[k] = {k, image ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    }
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = bindings;
    setInfo.pBindings = b.data();
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(device_, &setInfo, nullptr, &setLayout));
    setLayout_ = DescriptorSetLayout(device_, setLayout);

    std::vector<VkDescriptorPoolSize> sizes;
    if (bindings > images) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (bindings - images) * maxSets});
    if (images) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, images * maxSets});
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = maxSets;
    poolInfo.poolSizeCount = uint32_t(sizes.size());
    poolInfo.pPoolSizes = sizes.data();
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(device_, &poolInfo, nullptr, &pool));
    pool_ = DescriptorPool(device_, pool);

    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushConstantBytes};
    layout_ = makePipelineLayout(device_, {&setLayout, 1}, {&push, pushConstantBytes ? 1u : 0u});

    const ShaderModule module = makeShaderModule(device_, spirv.data(), spirv.size());
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, module, "main"};
    std::vector<VkSpecializationMapEntry> entries(specialization.size());
    for (uint32_t k = 0; k < entries.size(); ++k) entries[k] = {k, k * uint32_t(sizeof(uint32_t)), sizeof(uint32_t)};
    const VkSpecializationInfo constants{uint32_t(entries.size()), entries.data(), specialization.size_bytes(),
                                         specialization.data()};
    if (!specialization.empty()) info.stage.pSpecializationInfo = &constants;
    info.layout = layout_;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
    pipeline_ = Pipeline(device_, pipeline);
}

VkDescriptorSet ComputeKernel::makeSet(std::initializer_list<KernelBinding> bindings) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool_;
    alloc.descriptorSetCount = 1;
    VkDescriptorSetLayout layouts[] = {setLayout_.get()};
    alloc.pSetLayouts = layouts;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateDescriptorSets(device_, &alloc, &set));
    // Sized up front: the writes point into these.
    std::vector<VkDescriptorBufferInfo> buffers(bindings.size());
    std::vector<VkDescriptorImageInfo> images(bindings.size());
    std::vector<VkWriteDescriptorSet> writes(bindings.size());
    uint32_t k = 0;
    for (const KernelBinding& b : bindings) {
        const bool image = (storageImages_ >> k) & 1u;
        if (image != (b.image != VK_NULL_HANDLE) || (!image && !b.buffer))
            throw Error(strf("compute kernel: binding %u given a %s, the kernel has a storage %s there", k,
                             image ? "buffer" : "image", image ? "image" : "buffer"));
        writes[k] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[k].dstSet = set;
        writes[k].dstBinding = k;
        writes[k].descriptorCount = 1;
        writes[k].descriptorType = image ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        if (image) {
            images[k] = {VK_NULL_HANDLE, b.image, VK_IMAGE_LAYOUT_GENERAL};
            writes[k].pImageInfo = &images[k];
        } else {
            buffers[k] = {b.buffer->handle(), 0, VK_WHOLE_SIZE};
            writes[k].pBufferInfo = &buffers[k];
        }
        ++k;
    }
    vkUpdateDescriptorSets(device_, uint32_t(writes.size()), writes.data(), 0, nullptr);
    return set;
}

void ComputeKernel::resetSets() { VK_CHECK(vkResetDescriptorPool(device_, pool_, 0)); }

void ComputeKernel::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t groupsX,
                             uint32_t groupsY) const {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set, 0, nullptr);
    if (pushBytes_) vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
    vkCmdDispatch(cmd, groupsX, groupsY, 1);
}

void ComputeKernel::dispatchIndirect(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, const Buffer& args,
                                     VkDeviceSize offset) const {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set, 0, nullptr);
    if (pushBytes_) vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
    vkCmdDispatchIndirect(cmd, args.handle(), offset);
}

void bufferBarrier(VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
    VkBufferMemoryBarrier barrier{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    barrier.srcAccessMask = srcAccess;
    barrier.dstAccessMask = dstAccess;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.buffer = buffer;
    barrier.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 1, &barrier, 0, nullptr);
}

void computeBarrier(VkCommandBuffer cmd) {
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                            VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
}

namespace {
constexpr VkBufferUsageFlags kUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

void hostToDevice(VkCommandBuffer cmd, const Buffer& from, const Buffer& to, VkDeviceSize bytes) {
    VkBufferCopy copy{0, 0, bytes};
    vkCmdCopyBuffer(cmd, from.handle(), to.handle(), 1, &copy);
    computeBarrier(cmd);
}
}  // namespace

Buffer deviceBufferWith(Context& context, const void* data, VkDeviceSize bytes) {
    // At least 16 bytes (no zero-sized buffers); only `bytes` are read from data, the rest is zero.
    const VkDeviceSize size = std::max<VkDeviceSize>(bytes, 16);
    Buffer device(context, size, kUsage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    Buffer staging = Buffer::hostVisible(context, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    std::memset(staging.mapped(), 0, size);
    if (data && bytes) std::memcpy(staging.mapped(), data, bytes);
    context.submitAndWait("upload", [&](VkCommandBuffer cmd) { hostToDevice(cmd, staging, device, size); });
    return device;
}

void computeToHostBarrier(VkCommandBuffer cmd) {
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    toHost.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr,
                         0, nullptr);
}

Buffer deviceBuffer(Context& context, VkDeviceSize bytes) { return deviceBufferWith(context, nullptr, bytes); }

void readBack(Context& context, const Buffer& buffer, void* out, VkDeviceSize bytes) {
    Buffer staging = Buffer::hostVisible(context, std::max<VkDeviceSize>(bytes, 16), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    context.submitAndWait("readback", [&](VkCommandBuffer cmd) {
        computeBarrier(cmd);  // earlier submissions' shader writes, before the copy reads them
        VkBufferCopy copy{0, 0, bytes};
        vkCmdCopyBuffer(cmd, buffer.handle(), staging.handle(), 1, &copy);
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0,
                             nullptr);
    });
    std::memcpy(out, staging.mapped(), bytes);
}

}  // namespace luz::vk
