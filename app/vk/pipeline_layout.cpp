#include "vk/pipeline_layout.h"

#include "vk/check.h"

namespace luz::vk {

PipelineLayout makePipelineLayout(VkDevice device, std::span<const VkDescriptorSetLayout> setLayouts,
                                  std::span<const VkPushConstantRange> pushRanges) {
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = uint32_t(setLayouts.size());
    info.pSetLayouts = setLayouts.data();
    info.pushConstantRangeCount = uint32_t(pushRanges.size());
    info.pPushConstantRanges = pushRanges.data();
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &layout));
    return PipelineLayout(device, layout);
}

}  // namespace luz::vk
