// The raw rate of the device's rasterizer.
#include "bench/raster_rate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "spirv/raw_raster_frag.h"
#include "spirv/raw_raster_vert.h"
#include "vk/buffer.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/handle.h"
#include "vk/image.h"
#include "vk/render_pass.h"
#include "vk/timer.h"

namespace luz {

RasterRate measureRasterRate(vk::Context& context, uint32_t width, uint32_t height, uint32_t triangles,
                             double pixelsPerTriangle, uint32_t drawCount) {
    const VkDevice device = context.device();
    vk::Image color(context, width, height, VK_FORMAT_R32_UINT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    vk::Image depth(context, width, height, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                    VK_IMAGE_ASPECT_DEPTH_BIT);
    vk::ColorDepthPassDesc desc;
    desc.colorFormat = VK_FORMAT_R32_UINT;
    desc.depthFormat = VK_FORMAT_D32_SFLOAT;
    const vk::RenderPass pass = vk::makeColorDepthRenderPass(device, desc);
    const vk::Framebuffer framebuffer = vk::makeFramebuffer(device, pass, color.view(), depth.view(), width, height);

    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    VkPipelineLayout layoutHandle = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(device, &layoutInfo, nullptr, &layoutHandle));
    vk::PipelineLayout layout(device, layoutHandle);
    const auto vert = vk::makeShaderModule(device, spirv_raw_raster_vert);
    const auto frag = vk::makeShaderModule(device, spirv_raw_raster_frag);
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main"},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main"}};
    VkVertexInputBindingDescription binding{0, sizeof(glm::vec4), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attribute{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0};
    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = 1;
    vertexInput.pVertexBindingDescriptions = &binding;
    vertexInput.vertexAttributeDescriptionCount = 1;
    vertexInput.pVertexAttributeDescriptions = &attribute;
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkViewport viewport{0, 0, float(width), float(height), 0, 1};
    VkRect2D scissor{{0, 0}, {width, height}};
    VkPipelineViewportStateCreateInfo viewportState{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewportState.viewportCount = 1;
    viewportState.pViewports = &viewport;
    viewportState.scissorCount = 1;
    viewportState.pScissors = &scissor;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depthState{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depthState.depthTestEnable = VK_TRUE;
    depthState.depthWriteEnable = VK_TRUE;
    depthState.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blendAttachment{};
    blendAttachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = 1;
    blend.pAttachments = &blendAttachment;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewportState;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depthState;
    info.pColorBlendState = &blend;
    info.layout = layout;
    info.renderPass = pass;
    VkPipeline pipelineHandle = VK_NULL_HANDLE;
    VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipelineHandle));
    vk::Pipeline pipeline(device, pipelineHandle);

    // Right triangles of area pixelsPerTriangle laid on a jittered grid, random depths.
    std::vector<glm::vec4> vertices(size_t(triangles) * 3);
    const double leg = std::sqrt(2.0 * pixelsPerTriangle);
    const float lx = float(2.0 * leg / width), ly = float(2.0 * leg / height);
    uint32_t state = 12345u;
    auto rnd = [&]() { state = state * 1664525u + 1013904223u; return float(state >> 8) / 16777216.0f; };
    for (uint32_t t = 0; t < triangles; ++t) {
        const float x = -1.0f + rnd() * (2.0f - lx), y = -1.0f + rnd() * (2.0f - ly), z = rnd();
        vertices[3 * t] = {x, y, z, 1};
        vertices[3 * t + 1] = {x + lx, y, z, 1};
        vertices[3 * t + 2] = {x, y + ly, z, 1};
    }
    auto vb = vk::Buffer::hostVisible(context, vertices.size() * sizeof(glm::vec4), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    vb.upload(std::span<const glm::vec4>(vertices));
    vk::GpuTimer timer(context, 1);
    context.submitAndWait("raster rate", [&](VkCommandBuffer cmd) {
        timer.reset(cmd);
        const uint32_t scope = timer.begin(cmd, "raw");
        VkClearValue clears[2];
        clears[0].color.uint32[0] = 0xFFFFFFFFu;
        clears[1].depthStencil = {1.0f, 0};
        VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        begin.renderPass = pass;
        begin.framebuffer = framebuffer;
        begin.renderArea = scissor;
        begin.clearValueCount = 2;
        begin.pClearValues = clears;
        vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        const VkDeviceSize offset = 0;
        const VkBuffer handle = vb.handle();
        vkCmdBindVertexBuffers(cmd, 0, 1, &handle, &offset);
        const uint32_t perDraw = std::max(1u, triangles / std::max(drawCount, 1u));
        for (uint32_t first = 0; first < triangles; first += perDraw)
            vkCmdDraw(cmd, 3 * std::min(perDraw, triangles - first), 1, 3 * first, 0);
        vkCmdEndRenderPass(cmd);
        timer.end(cmd, scope);
    });
    const auto scopes = timer.read();
    RasterRate r;
    r.seconds = scopes.empty() ? 0.0 : scopes[0].milliseconds / 1e3;
    if (r.seconds > 0.0) {
        r.trianglesPerSecond = triangles / r.seconds;
        r.pixelsPerSecond = triangles * pixelsPerTriangle / r.seconds;
    }
    return r;
}

}  // namespace luz
