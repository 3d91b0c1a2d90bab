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
#include "vk/graphics_pipeline.h"
#include "vk/handle.h"
#include "vk/image.h"
#include "vk/render_pass.h"
#include "vk/timer.h"
#include "vk/pipeline_layout.h"

namespace luz {

RasterRate measureRasterRate(vk::Context& context, uint32_t width, uint32_t height, uint32_t triangles,
                             double pixelsPerTriangle, uint32_t drawCount) {
    const VkDevice device = context.device();
    vk::Image color(context, width, height, VK_FORMAT_R32_UINT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    vk::Image depth(context, width, height, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                    VK_IMAGE_ASPECT_DEPTH_BIT);
    vk::ColorDepthPassDesc passDesc;
    passDesc.colorFormat = VK_FORMAT_R32_UINT;
    passDesc.depthFormat = VK_FORMAT_D32_SFLOAT;
    const vk::RenderPass pass = vk::makeColorDepthRenderPass(device, passDesc);
    const vk::Framebuffer framebuffer = vk::makeFramebuffer(device, pass, color.view(), depth.view(), width, height);

    const vk::PipelineLayout layout = vk::makePipelineLayout(device, {}, {});
    const auto vert = vk::makeShaderModule(device, spirv_raw_raster_vert);
    const auto frag = vk::makeShaderModule(device, spirv_raw_raster_frag);
    const VkVertexInputBindingDescription binding{0, sizeof(glm::vec4), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attribute{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0};
    vk::GraphicsPipelineDesc desc;
    desc.vertex = vert;
    desc.fragment = frag;
    desc.bindings = std::span(&binding, 1);
    desc.attributes = std::span(&attribute, 1);
    desc.colorWriteMask = VK_COLOR_COMPONENT_R_BIT;
    desc.layout = layout;
    desc.renderPass = pass;
    const vk::Pipeline pipeline = vk::makeGraphicsPipeline(device, desc);
    const VkViewport viewport{0, 0, float(width), float(height), 0, 1};
    const VkRect2D scissor{{0, 0}, {width, height}};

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
        vkCmdSetViewport(cmd, 0, 1, &viewport);
        vkCmdSetScissor(cmd, 0, 1, &scissor);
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
