#include "render/raster/raster_texture_set.h"

#include <algorithm>

#include "shared/texture.h"
#include "vk/check.h"
#include "vk/context.h"

namespace luz {

RasterTextureSet::RasterTextureSet(vk::Context& context) : context_(context) {
    const VkDevice device = context.device();
    const uint32_t bindings[3] = {shared::kRasterTexelBinding, shared::kRasterTextureBinding,
                                  shared::kRasterMaterialBinding};
    VkDescriptorSetLayoutBinding layoutBindings[3]{};
    for (uint32_t b = 0; b < 3; ++b)
        layoutBindings[b] = {bindings[b], VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = 3;
    setInfo.pBindings = layoutBindings;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(device, &setInfo, nullptr, &setLayout));
    layout_ = vk::DescriptorSetLayout(device, setLayout);
    const VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 3};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = 1;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = &poolSize;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(device, &poolInfo, nullptr, &pool));
    pool_ = vk::DescriptorPool(device, pool);
    VkDescriptorSetAllocateInfo allocInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    allocInfo.descriptorPool = pool_;
    allocInfo.descriptorSetCount = 1;
    allocInfo.pSetLayouts = &setLayout;
    VK_CHECK(vkAllocateDescriptorSets(device, &allocInfo, &set_));
}

void RasterTextureSet::uploadMaterials(const TexturePack& pack) {
    if (!pack.materials.empty()) buffers_[2].upload(std::span<const glm::vec4>(pack.materials));
}

void RasterTextureSet::upload(const TexturePack& pack) {
    auto storage = [&](const void* data, size_t bytes) {
        auto b = vk::Buffer::hostVisible(context_, std::max<VkDeviceSize>(16, bytes), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        if (bytes) b.upload(std::span<const uint8_t>(static_cast<const uint8_t*>(data), bytes));
        return b;
    };
    buffers_[0] = storage(pack.texels.data(), pack.texels.size() * sizeof(uint32_t));
    buffers_[1] = storage(pack.records.data(), pack.records.size() * sizeof(glm::uvec4));
    buffers_[2] = storage(pack.materials.data(), pack.materials.size() * sizeof(glm::vec4));
    const uint32_t bindings[3] = {shared::kRasterTexelBinding, shared::kRasterTextureBinding,
                                  shared::kRasterMaterialBinding};
    VkDescriptorBufferInfo infos[3];
    VkWriteDescriptorSet writes[3];
    for (uint32_t b = 0; b < 3; ++b) {
        infos[b] = {buffers_[b].handle(), 0, VK_WHOLE_SIZE};
        writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[b].dstSet = set_;
        writes[b].dstBinding = bindings[b];
        writes[b].descriptorCount = 1;
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(context_.device(), 3, writes, 0, nullptr);
}

}  // namespace luz
