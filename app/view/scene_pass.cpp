// luz view's scene pass (see scene_pass.h).
#include "view/scene_pass.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <set>

#include "radiosity/mesh/patch_mesh.h"
#include "render/raster/visibility.h"
#include "shared/raster.h"
#include "shared/view.h"
#include "shared/texture.h"
#include "spirv/gouraud_frag.h"
#include "spirv/gouraud_textured_frag.h"
#include "spirv/gouraud_textured_vert.h"
#include "spirv/gouraud_vert.h"
#include "spirv/view_wire_frag.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/graphics_pipeline.h"
#include "vk/render_pass.h"
#include "vk/pipeline_layout.h"

namespace luz::view {
namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
constexpr VkFormat kVisibilityFormat = VK_FORMAT_R32G32B32A32_UINT;  // VisibilitySample, as render/raster/gouraud_raster

vk::RenderPass makeRenderPass(VkDevice device, bool visibility) {
    vk::ColorDepthPassDesc desc;
    if (visibility) desc.secondColorFormat = kVisibilityFormat;
    desc.colorFormat = kColorFormat;
    desc.colorFinalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    desc.depthFormat = kDepthFormat;
    // Before: the previous frame's present pass sampled the colour, or a copy read/wrote it.
    // After: the present pass samples it, or a readback copies it.
    desc.before = {VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                       VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
    desc.after = {VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT};
    if (visibility) {  // the ray pass's compute steps read and write what the pass wrote
        desc.before.stages |= VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
        desc.before.access |= VK_ACCESS_SHADER_WRITE_BIT;
        desc.after.stages |= VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
        desc.after.access |= VK_ACCESS_SHADER_WRITE_BIT;
    }
    return vk::makeColorDepthRenderPass(device, desc);
}

// Textured scenes are filled with luz render's textured Gouraud pair (render/raster/gouraud_raster), so
// they show irradiance x texel reflectance here too. Untextured scenes keep the plain pair: on
// lavapipe the textured one's extra varyings and per-fragment material fetch cost the Cornell
// box at 1280 x 720 2.6x its frame time (docs/view.md). The wireframe needs no textures.
enum class Fill { plain, textured, wire };

vk::Pipeline makePipeline(VkDevice device, VkRenderPass pass, VkPipelineLayout layout, Fill fill, uint32_t colorAttachments = 1) {
    const bool wire = fill == Fill::wire, textured = fill == Fill::textured;
    const auto vert = textured ? vk::makeShaderModule(device, spirv_gouraud_textured_vert)
                               : vk::makeShaderModule(device, spirv_gouraud_vert);
    const auto frag = wire       ? vk::makeShaderModule(device, spirv_view_wire_frag)
                      : textured ? vk::makeShaderModule(device, spirv_gouraud_textured_frag)
                                 : vk::makeShaderModule(device, spirv_gouraud_frag);
    const VkVertexInputBindingDescription binding = rasterVertexBinding();
    vk::GraphicsPipelineDesc desc;
    desc.vertex = vert;
    desc.fragment = frag;
    desc.bindings = std::span(&binding, 1);
    desc.attributes = rasterVertexAttributes().first(textured ? 6 : 3);
    desc.cullMode = VK_CULL_MODE_BACK_BIT;  // as the Gouraud pass of luz render
    desc.layout = layout;
    desc.renderPass = pass;
    desc.colorAttachments = colorAttachments;
    if (wire) {
        desc.cullMode = VK_CULL_MODE_NONE;
        desc.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
        desc.depthCompare = VK_COMPARE_OP_LESS_OR_EQUAL;  // edges lie on the surfaces they bound
        desc.depthWrite = false;
    }
    return vk::makeGraphicsPipeline(device, desc);
}

}  // namespace

std::vector<uint32_t> patchEdgeIndices(const PatchMesh& mesh) {
    // A patch's outline: the edges of its polygons that no other polygon of the same patch shares
    // (a grouped patch's inner edges appear twice). Edges shared by two patches are drawn once.
    std::set<std::pair<uint32_t, uint32_t>> edges;
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        uses.clear();
        for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k) {
            const PatchPolygon p = mesh.polygon(i, k);
            for (uint32_t c = 0; c < p.cornerCount; ++c) {
                const uint32_t a = p.corners[c], b = p.corners[(c + 1) % p.cornerCount];
                ++uses[{std::min(a, b), std::max(a, b)}];
            }
        }
        for (const auto& [edge, count] : uses)
            if (count == 1) edges.insert(edge);
    }
    std::vector<uint32_t> out;
    out.reserve(edges.size() * 2);
    for (const auto& [a, b] : edges) out.push_back(a), out.push_back(b);
    return out;
}

std::vector<uint32_t> rasterEdgeIndices(const PatchMesh& mesh, std::span<const uint32_t> meshEdges) {
    constexpr uint32_t kNone = 0xffffffffu;
    std::vector<uint32_t> first(mesh.vertices.size(), kNone);
    const std::vector<uint32_t> corners = mesh.triangleIndices();
    for (uint32_t i = 0; i < corners.size(); ++i)
        if (first[corners[i]] == kNone) first[corners[i]] = i;
    std::vector<uint32_t> out;
    out.reserve(meshEdges.size());
    for (size_t k = 0; k + 1 < meshEdges.size(); k += 2) {
        const uint32_t a = first[meshEdges[k]], b = first[meshEdges[k + 1]];
        if (a != kNone && b != kNone) out.push_back(a), out.push_back(b);
    }
    return out;
}

ScenePass::ScenePass(vk::Context& context, VkExtent2D extent) : context_(context), textures_(context) {
    const VkDevice device = context.device();
    renderPass_ = makeRenderPass(device, false);
    const VkPushConstantRange push[2] = {
        {VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(shared::RasterPushConstants)},
        {VK_SHADER_STAGE_FRAGMENT_BIT, shared::kWirePushOffset, sizeof(shared::WirePushConstants)}};
    // Set 0: the textures the fill pipeline's fragment stage samples (render/raster/raster_texture_set).
    const VkDescriptorSetLayout setLayout = textures_.layout();
    layout_ = vk::makePipelineLayout(device, {&setLayout, 1}, {push, 2});
    fill_ = makePipeline(device, renderPass_, layout_, Fill::plain);
    fillTextured_ = makePipeline(device, renderPass_, layout_, Fill::textured);
    wire_ = makePipeline(device, renderPass_, layout_, Fill::wire);
    visibilityPass_ = makeRenderPass(device, true);
    fillVisibility_ = makePipeline(device, visibilityPass_, layout_, Fill::plain, 2);
    fillTexturedVisibility_ = makePipeline(device, visibilityPass_, layout_, Fill::textured, 2);
    resize(extent);
}

void ScenePass::resize(VkExtent2D extent) {
    const uint32_t maxSide = context_.report().maxImageDimension2D;
    extent.width = std::clamp(extent.width, 1u, maxSide);
    extent.height = std::clamp(extent.height, 1u, maxSide);
    extent_ = extent;
    framebuffer_.reset();
    visibilityFramebuffer_.reset();
    visibility_ = vk::Image();
    visibilityBuffer_ = vk::Buffer();
    color_ = vk::Image(context_, extent.width, extent.height, kColorFormat,
                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                           VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_STORAGE_BIT,
                       VK_IMAGE_ASPECT_COLOR_BIT);
    depth_ = vk::Image(context_, extent.width, extent.height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                       VK_IMAGE_ASPECT_DEPTH_BIT);
    framebuffer_ = vk::makeFramebuffer(context_.device(), renderPass_, color_.view(), depth_.view(), extent.width, extent.height);
    transfer_ = vk::Buffer::hostVisible(context_, VkDeviceSize(extent.width) * extent.height * 16,
                                        VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
}

void ScenePass::setMesh(const RasterMesh& mesh, std::span<const uint32_t> edgeIndices) {
    vertices_ = vk::Buffer::hostVisible(context_, std::max<VkDeviceSize>(16, mesh.vertices.size() * sizeof(RasterVertex)),
                                        VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    indices_ = vk::Buffer::hostVisible(context_, std::max<VkDeviceSize>(16, mesh.indices.size() * sizeof(uint32_t)),
                                       VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    edges_ = vk::Buffer::hostVisible(context_, std::max<VkDeviceSize>(16, edgeIndices.size() * sizeof(uint32_t)),
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    indices_.upload(std::span<const uint32_t>(mesh.indices));
    edges_.upload(edgeIndices);
    indexCount_ = uint32_t(mesh.indices.size());
    edgeCount_ = uint32_t(edgeIndices.size());
    background_ = mesh.background;
    textured_ = !mesh.textures.empty();
    textures_.upload(mesh.textures);  // once per mesh, not per frame
    updateRadiance(mesh);
}

void ScenePass::updateMaterials(const RasterMesh& mesh) { textures_.uploadMaterials(mesh.textures); }

void ScenePass::updateRadiance(const RasterMesh& mesh) {
    vertices_.upload(std::span<const RasterVertex>(mesh.vertices));
}

void ScenePass::makeVisibilityTargets() {
    visibility_ = vk::Image(context_, extent_.width, extent_.height, kVisibilityFormat,
                            // SAMPLED only because the pass's final layout (the colour's) is a shader-read one
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                            VK_IMAGE_ASPECT_COLOR_BIT);
    visibilityFramebuffer_ = vk::makeFramebuffer(context_.device(), visibilityPass_, color_.view(), depth_.view(),
                                                 extent_.width, extent_.height, visibility_.view());
    visibilityBuffer_ = vk::Buffer(context_, VkDeviceSize(extent_.width) * extent_.height * sizeof(VisibilitySample),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                       VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                   VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
}

void ScenePass::beginFill(VkCommandBuffer cmd, VkRenderPass pass, VkFramebuffer framebuffer, uint32_t clearCount,
                          const glm::mat4& clipFromWorld, VkPipeline plain, VkPipeline textured) {
    VkClearValue clears[3];
    // As render/raster/gouraud_raster: the sky's radiance where no surface is, its alpha marking it as
    // light (the exposure leaves emitters out); no triangle in the visibility buffer.
    const bool sky = background_ != glm::vec3(0.0f);
    clears[0].color = {{background_.x, background_.y, background_.z, sky ? 1.0f : 0.0f}};
    clears[1].depthStencil = {1.0f, 0};
    clears[2].color.uint32[0] = shared::kVisibilityNone;
    clears[2].color.uint32[1] = clears[2].color.uint32[2] = clears[2].color.uint32[3] = 0u;
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = pass;
    begin.framebuffer = framebuffer;
    begin.renderArea = {{0, 0}, extent_};
    begin.clearValueCount = clearCount;
    begin.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    const VkViewport viewport{0.0f, 0.0f, float(extent_.width), float(extent_.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, extent_};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    const shared::RasterPushConstants push{clipFromWorld};
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
    const VkDeviceSize offset = 0;
    const VkBuffer vb = vertices_.handle();
    vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, textured_ ? textured : plain);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, textures_.set(), 0, nullptr);
    vkCmdBindIndexBuffer(cmd, indices_.handle(), 0, VK_INDEX_TYPE_UINT32);
    if (indexCount_) vkCmdDrawIndexed(cmd, indexCount_, 1, 0, 0, 0);
}

void ScenePass::record(VkCommandBuffer cmd, const glm::mat4& clipFromWorld, bool wireframe, const glm::vec3& wireRadiance) {
    beginFill(cmd, renderPass_, framebuffer_, 2, clipFromWorld, fill_, fillTextured_);
    if (wireframe && edgeCount_) {
        const shared::WirePushConstants wire{glm::vec4(wireRadiance, 0.0f)};
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, wire_);
        vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, shared::kWirePushOffset, sizeof(wire), &wire);
        vkCmdBindIndexBuffer(cmd, edges_.handle(), 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, edgeCount_, 1, 0, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
}

void ScenePass::recordWithVisibility(VkCommandBuffer cmd, const glm::mat4& clipFromWorld) {
    if (!visibilityBuffer_.handle()) makeVisibilityTargets();
    beginFill(cmd, visibilityPass_, visibilityFramebuffer_, 3, clipFromWorld, fillVisibility_, fillTexturedVisibility_);
    vkCmdEndRenderPass(cmd);
    // The render pass left the visibility attachment in the colour's final layout (shader read).
    vk::transitionImage(cmd, visibility_.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                        VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                        VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    // The previous frame's compute reads of the buffer are behind this frame's fence wait and the
    // render pass's external dependency; the copy then feeds this frame's compute steps.
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, visibility_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, visibilityBuffer_.handle(), 1, &copy);
    VkMemoryBarrier done{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    done.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    done.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &done, 0, nullptr, 0,
                         nullptr);
}

void ScenePass::recordVisibilityReadback(VkCommandBuffer cmd) {
    const VkDeviceSize bytes = VkDeviceSize(extent_.width) * extent_.height * sizeof(VisibilitySample);
    if (!visibilityHost_.handle() || visibilityHost_.size() != bytes)
        visibilityHost_ = vk::Buffer::hostVisible(context_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};  // recordWithVisibility's copy into the buffer
    before.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0,
                         nullptr);
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, visibilityBuffer_.handle(), visibilityHost_.handle(), 1, &region);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    toHost.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
}

std::span<const VisibilitySample> ScenePass::visibilityReadback() const {
    if (!visibilityHost_.handle()) return {};
    return {static_cast<const VisibilitySample*>(visibilityHost_.mapped()), size_t(extent_.width) * extent_.height};
}

void ScenePass::recordReadback(VkCommandBuffer cmd, VkImage source) {
    const VkImage image = source ? source : color_.handle();
    vk::transitionImage(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                        VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, transfer_.handle(), 1, &copy);
    VkBufferMemoryBarrier toHost{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    toHost.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    toHost.srcQueueFamilyIndex = toHost.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    toHost.buffer = transfer_.handle();
    toHost.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &toHost, 0, nullptr);
    vk::transitionImage(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                        VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
}

ImageRGB ScenePass::readback(float scale) const {
    ImageRGB image(extent_.width, extent_.height);
    image.emitterMask.resize(size_t(extent_.width) * extent_.height);
    const float* texels = static_cast<const float*>(transfer_.mapped());
    for (size_t i = 0; i < size_t(extent_.width) * extent_.height; ++i) {
        image.rgb[3 * i] = texels[4 * i] * scale;
        image.rgb[3 * i + 1] = texels[4 * i + 1] * scale;
        image.rgb[3 * i + 2] = texels[4 * i + 2] * scale;
        image.emitterMask[i] = texels[4 * i + 3] > 0.5f ? 1 : 0;
    }
    return image;
}

}  // namespace luz::view
