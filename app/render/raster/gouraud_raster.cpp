// The Gouraud raster pass: offscreen render pass, one pipeline, one draw, readback.
#include "render/raster/gouraud_raster.h"

#include <cstring>

#include "core/error.h"
#include "render/camera_math.h"
#include "render/raster/subpixel.h"
#include "shared/raster.h"
#include "spirv/gouraud_textured_frag.h"
#include "spirv/gouraud_textured_vert.h"
#include "vk/check.h"
#include "vk/graphics_pipeline.h"
#include "vk/render_pass.h"
#include "vk/context.h"
#include "vk/timer.h"
#include "vk/pipeline_layout.h"

namespace luz {
namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
constexpr VkFormat kVisibilityFormat = VK_FORMAT_R32G32B32A32_UINT;
static_assert(shared::kVisibilityNone == kNoTriangle, "one 'no triangle' for the raster and the ray pass");

vk::RenderPass makeRenderPass(VkDevice device) {
    vk::ColorDepthPassDesc desc;
    desc.colorFormat = kColorFormat;
    desc.colorFinalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    desc.depthFormat = kDepthFormat;
    desc.secondColorFormat = kVisibilityFormat;
    // Before: the last readback copied the colour out, the last draw wrote the depth. After: the
    // colour result is copied out: the attachment writes are made visible to the copy.
    desc.before = {VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                       VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
    desc.after = {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT};
    return vk::makeColorDepthRenderPass(device, desc);
}

vk::Pipeline makePipeline(VkDevice device, VkRenderPass pass, VkPipelineLayout layout) {
    const auto vert = vk::makeShaderModule(device, spirv_gouraud_textured_vert);
    const auto frag = vk::makeShaderModule(device, spirv_gouraud_textured_frag);
    const VkVertexInputBindingDescription binding = rasterVertexBinding();
    vk::GraphicsPipelineDesc desc;
    desc.vertex = vert;
    desc.fragment = frag;
    desc.bindings = std::span(&binding, 1);
    desc.attributes = rasterVertexAttributes();
    desc.colorAttachments = 2;
    desc.cullMode = VK_CULL_MODE_BACK_BIT;  // glTF: one-sided unless doubleSided (then both sides are patches)
    desc.layout = layout;
    desc.renderPass = pass;
    return vk::makeGraphicsPipeline(device, desc);
}

}  // namespace

VkVertexInputBindingDescription rasterVertexBinding() {
    return {0, sizeof(RasterVertex), VK_VERTEX_INPUT_RATE_VERTEX};
}

std::span<const VkVertexInputAttributeDescription, 6> rasterVertexAttributes() {
    static const VkVertexInputAttributeDescription attributes[6] = {
        {shared::kRasterPositionLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(RasterVertex, position)},
        {shared::kRasterRadianceLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(RasterVertex, radiance)},
        {shared::kRasterEmitterLocation, 0, VK_FORMAT_R32_SFLOAT, offsetof(RasterVertex, emitter)},
        {shared::kRasterBaseUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(RasterVertex, baseUv)},
        {shared::kRasterEmissiveUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(RasterVertex, emissiveUv)},
        {shared::kRasterMaterialLocation, 0, VK_FORMAT_R32_UINT, offsetof(RasterVertex, material)}};
    return attributes;
}

GouraudRaster::GouraudRaster(vk::Context& context, uint32_t width, uint32_t height)
    : context_(context), width_(width), height_(height), textures_(context) {
    const uint32_t maxSide = context.report().maxImageDimension2D;
    if (width == 0 || height == 0 || width > maxSide || height > maxSide)
        throw Error("image size " + std::to_string(width) + " x " + std::to_string(height) + " is outside 1.." +
                    std::to_string(maxSide) + " on " + context.report().name);
    const VkDevice device = context.device();
    color_ = vk::Image(context, width, height, kColorFormat,
                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    depth_ = vk::Image(context, width, height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                       VK_IMAGE_ASPECT_DEPTH_BIT);
    visibilityImage_ = vk::Image(context, width, height, kVisibilityFormat,
                                 VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT);
    renderPass_ = makeRenderPass(device);
    framebuffer_ = vk::makeFramebuffer(device, renderPass_, color_.view(), depth_.view(), width, height,
                                       visibilityImage_.view());

    // Set 0: the textures the fragment stage samples (render/raster/raster_texture_set).
    const VkDescriptorSetLayout setLayout = textures_.layout();
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(shared::RasterPushConstants)};
    layout_ = vk::makePipelineLayout(device, {&setLayout, 1}, {&push, 1});
    pipeline_ = makePipeline(device, renderPass_, layout_);
    const VkDeviceSize pixelBytes = VkDeviceSize(width) * height * 16;
    readback_ = vk::Buffer::hostVisible(context, pixelBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    visibilityReadback_ = vk::Buffer::hostVisible(context, pixelBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    visibilityDevice_ = vk::Buffer(context, pixelBytes,
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                       VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                   VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
}

ImageRGB GouraudRaster::render(const RasterMesh& mesh, const Camera& camera, float sceneDiagonal, double* gpuMilliseconds) {
    upload(mesh);
    return draw(camera, sceneDiagonal, gpuMilliseconds);
}

void GouraudRaster::upload(const RasterMesh& mesh) {
    const VkDeviceSize vertexBytes = std::max<VkDeviceSize>(16, mesh.vertices.size() * sizeof(RasterVertex));
    const VkDeviceSize indexBytes = std::max<VkDeviceSize>(16, mesh.indices.size() * sizeof(uint32_t));
    vertices_ = vk::Buffer::hostVisible(context_, vertexBytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    indices_ = vk::Buffer::hostVisible(context_, indexBytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    vertices_.upload(std::span<const RasterVertex>(mesh.vertices));
    indices_.upload(std::span<const uint32_t>(mesh.indices));
    textures_.upload(mesh.textures);
    indexCount_ = uint32_t(mesh.indices.size());
    background_ = mesh.background;
}

ImageRGB GouraudRaster::draw(const Camera& camera, float sceneDiagonal, double* gpuMilliseconds, glm::vec2 subpixel) {
    if (!vertices_.handle()) throw Error("raster pass: draw() before upload()");
    shared::RasterPushConstants push{jitteredClipFromWorld(
        clipFromWorld(camera, float(width_) / float(height_), sceneDiagonal), subpixel, width_, height_)};
    vk::GpuTimer timer(context_, 1);
    context_.submitAndWait("raster", [&](VkCommandBuffer cmd) {
        timer.reset(cmd);
        const uint32_t scope = timer.begin(cmd, "raster");
        VkClearValue clears[3];
        const bool sky = background_ != glm::vec3(0.0f);
        clears[0].color = {{background_.x, background_.y, background_.z, sky ? 1.0f : 0.0f}};
        clears[1].depthStencil = {1.0f, 0};
        clears[2].color.uint32[0] = shared::kVisibilityNone;
        clears[2].color.uint32[1] = clears[2].color.uint32[2] = clears[2].color.uint32[3] = 0u;
        VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        begin.renderPass = renderPass_;
        begin.framebuffer = framebuffer_;
        begin.renderArea = {{0, 0}, {width_, height_}};
        begin.clearValueCount = 3;
        begin.pClearValues = clears;
        vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, textures_.set(), 0, nullptr);
        VkViewport viewport{0.0f, 0.0f, float(width_), float(height_), 0.0f, 1.0f};
        VkRect2D scissor{{0, 0}, {width_, height_}};
        vkCmdSetViewport(cmd, 0, 1, &viewport);
        vkCmdSetScissor(cmd, 0, 1, &scissor);
        vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
        const VkDeviceSize offset = 0;
        const VkBuffer vb = vertices_.handle();
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
        vkCmdBindIndexBuffer(cmd, indices_.handle(), 0, VK_INDEX_TYPE_UINT32);
        if (indexCount_ > 0) vkCmdDrawIndexed(cmd, indexCount_, 1, 0, 0, 0);
        vkCmdEndRenderPass(cmd);
        VkBufferImageCopy copy{};
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = {width_, height_, 1};
        vkCmdCopyImageToBuffer(cmd, color_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &copy);
        vkCmdCopyImageToBuffer(cmd, visibilityImage_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               visibilityReadback_.handle(), 1, &copy);
        vkCmdCopyImageToBuffer(cmd, visibilityImage_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               visibilityDevice_.handle(), 1, &copy);
        // Host reads of the readbacks; the device copy is for later submissions' compute shaders.
        VkMemoryBarrier done{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        done.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        done.dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &done, 0, nullptr,
                             0, nullptr);
        timer.end(cmd, scope);
    });
    if (gpuMilliseconds) {
        const auto scopes = timer.read();
        *gpuMilliseconds = scopes.empty() ? 0.0 : scopes[0].milliseconds;
    }

    ImageRGB image(width_, height_);
    image.emitterMask.resize(size_t(width_) * height_);
    const float* texels = static_cast<const float*>(readback_.mapped());
    for (size_t i = 0; i < size_t(width_) * height_; ++i) {
        image.rgb[3 * i] = texels[4 * i];
        image.rgb[3 * i + 1] = texels[4 * i + 1];
        image.rgb[3 * i + 2] = texels[4 * i + 2];
        image.emitterMask[i] = texels[4 * i + 3] > 0.5f ? 1 : 0;
    }
    visibility_.resize(size_t(width_) * height_);
    std::memcpy(visibility_.data(), visibilityReadback_.mapped(), visibility_.size() * sizeof(VisibilitySample));
    return image;
}

}  // namespace luz
