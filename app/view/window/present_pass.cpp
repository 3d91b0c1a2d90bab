// luz view's present pass (see present_pass.h).
#include "view/window/present_pass.h"

#include "shared/view.h"
#include "spirv/view_present_frag.h"
#include "spirv/view_present_vert.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/graphics_pipeline.h"
#include "vk/pipeline_layout.h"

namespace luz::view {

PresentPass::PresentPass(vk::Context& context, VkRenderPass swapchainPass, bool swapchainEncodesSrgb)
    : device_(context.device()), encodeSrgb_(!swapchainEncodesSrgb) {
    VkDescriptorSetLayoutBinding binding{shared::kPresentImageBinding, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, 1,
                                         VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = 1;
    setInfo.pBindings = &binding;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(device_, &setInfo, nullptr, &setLayout));
    setLayout_ = vk::DescriptorSetLayout(device_, setLayout);

    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, 1};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = 1;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(device_, &poolInfo, nullptr, &pool));
    pool_ = vk::DescriptorPool(device_, pool);
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool_;
    alloc.descriptorSetCount = 1;
    const VkDescriptorSetLayout layouts[1] = {setLayout_};
    alloc.pSetLayouts = layouts;
    VK_CHECK(vkAllocateDescriptorSets(device_, &alloc, &set_));

    const VkPushConstantRange push{VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(shared::PresentPushConstants)};
    layout_ = vk::makePipelineLayout(device_, {layouts, 1}, {&push, 1});

    const auto vert = vk::makeShaderModule(device_, spirv_view_present_vert);
    const auto frag = vk::makeShaderModule(device_, spirv_view_present_frag);
    vk::GraphicsPipelineDesc desc;
    desc.vertex = vert;
    desc.fragment = frag;
    desc.layout = layout_;
    desc.renderPass = swapchainPass;
    pipeline_ = vk::makeGraphicsPipeline(device_, desc);
}

void PresentPass::setSource(VkImageView sceneColor) {
    VkDescriptorImageInfo image{VK_NULL_HANDLE, sceneColor, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set_;
    write.dstBinding = shared::kPresentImageBinding;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    write.pImageInfo = &image;
    vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void PresentPass::record(VkCommandBuffer cmd, VkExtent2D extent, float exposure) {
    const VkViewport viewport{0.0f, 0.0f, float(extent.width), float(extent.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, extent};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    const shared::PresentPushConstants push{exposure, encodeSrgb_ ? 1u : 0u};
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
    vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace luz::view
