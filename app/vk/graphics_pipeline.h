// A graphics pipeline for luz's passes: one vertex and one fragment shader, triangle lists (or
// what topology says), dynamic viewport and scissor, one colour attachment (no blending) and a
// depth test (ignored by passes without a depth attachment).
// Callers state only what differs: vertex layout, culling, depth comparison, colour mask.
#pragma once

#include <span>

#include "vk/handle.h"

namespace luz::vk {

struct GraphicsPipelineDesc {
    VkShaderModule vertex = VK_NULL_HANDLE;
    VkShaderModule fragment = VK_NULL_HANDLE;
    std::span<const VkVertexInputBindingDescription> bindings;
    std::span<const VkVertexInputAttributeDescription> attributes;
    VkCullModeFlags cullMode = VK_CULL_MODE_NONE;   // front faces are counter-clockwise
    VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkCompareOp depthCompare = VK_COMPARE_OP_LESS;  // depth test always on
    bool depthWrite = true;
    VkColorComponentFlags colorWriteMask = 0xF;
    uint32_t colorAttachments = 1;  // 2 with a ColorDepthPassDesc::secondColorFormat (same mask, no blending)
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkRenderPass renderPass = VK_NULL_HANDLE;
};

Pipeline makeGraphicsPipeline(VkDevice device, const GraphicsPipelineDesc& desc);

}  // namespace luz::vk
