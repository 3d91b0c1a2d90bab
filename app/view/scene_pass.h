// luz view's scene pass: the Gouraud radiosity mesh (and optionally its patch edges) drawn into a
// float32 target the size of the window, which the present pass tone-maps. The target can be read
// back (screenshots, exposure) and written by the ray passes' composite step (view/rays/device_ray_pass).
// The same shaders as render/raster/gouraud_raster, so a frame shows what `luz render` writes.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "render/raster/gouraud_raster.h"
#include "render/image.h"
#include "render/raster/raster_texture_set.h"
#include "vk/buffer.h"
#include "vk/handle.h"
#include "vk/image.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class ScenePass {
public:
    ScenePass(vk::Context& context, VkExtent2D extent);

    void resize(VkExtent2D extent);  // no frame may be in flight
    VkExtent2D extent() const { return extent_; }
    VkImageView colorView() const { return color_.view(); }

    // Geometry and textures once (indices, patch edges, mesh.textures); radiance whenever the
    // solution changes. Call only with no frame in flight (the buffers are rewritten in place).
    void setMesh(const RasterMesh& mesh, std::span<const uint32_t> edgeIndices);
    void updateRadiance(const RasterMesh& mesh);
    // The textured materials' factors changed (same pack otherwise): only those are re-uploaded.
    void updateMaterials(const RasterMesh& mesh);

    // Records the draw; the colour ends in SHADER_READ_ONLY_OPTIMAL for the present pass.
    void record(VkCommandBuffer cmd, const glm::mat4& clipFromWorld, bool wireframe, const glm::vec3& wireRadiance);
    // The same fill (no wireframe) with the visibility buffer beside it (render/raster/visibility.h, as
    // render/raster/gouraud_raster writes it), copied into visibilityBuffer() for the device ray pass.
    void recordWithVisibility(VkCommandBuffer cmd, const glm::mat4& clipFromWorld);
    const vk::Buffer& visibilityBuffer() const { return visibilityBuffer_; }
    // After recordWithVisibility in the same command buffer: a copy of the visibility buffer for
    // the host (the CPU twin's ray pass), read by visibilityReadback() after the fence.
    void recordVisibilityReadback(VkCommandBuffer cmd);
    std::span<const VisibilitySample> visibilityReadback() const;
    VkImage colorImage() const { return color_.handle(); }  // with STORAGE usage (the ray composite)
    // Records a copy of the colour (and emitter alpha) into a host buffer; readback() after the
    // fence. source: another rgba32f image of this extent in SHADER_READ_ONLY_OPTIMAL (the window's
    // sum of subpixel samples, view/still/subpixel_sum.h) instead of the target.
    void recordReadback(VkCommandBuffer cmd, VkImage source = VK_NULL_HANDLE);
    // The copy, its radiance times `scale` (a sum of N samples: 1 / N, as luz render scales its sum).
    ImageRGB readback(float scale = 1.0f) const;

private:
    vk::Context& context_;
    VkExtent2D extent_{};
    vk::Image color_, depth_;
    vk::RenderPass renderPass_;
    vk::Framebuffer framebuffer_;
    RasterTextureSet textures_;  // set 0 of the fill pipelines
    vk::PipelineLayout layout_;
    vk::Pipeline fill_, fillTextured_, wire_;  // fill_ for untextured meshes (cheaper on lavapipe)
    // The pass with the visibility attachment (made on first use, and again after a resize).
    void makeVisibilityTargets();
    void beginFill(VkCommandBuffer cmd, VkRenderPass pass, VkFramebuffer framebuffer, uint32_t clearCount,
                   const glm::mat4& clipFromWorld, VkPipeline plain, VkPipeline textured);
    vk::RenderPass visibilityPass_;
    vk::Pipeline fillVisibility_, fillTexturedVisibility_;
    vk::Image visibility_;
    vk::Framebuffer visibilityFramebuffer_;
    vk::Buffer visibilityBuffer_, visibilityHost_;
    vk::Buffer vertices_, indices_, edges_, transfer_;
    uint32_t indexCount_ = 0, edgeCount_ = 0;
    glm::vec3 background_{0.0f};  // RasterMesh::background: the sky's radiance, else 0
    bool textured_ = false;  // the mesh has textured materials: fill with fillTextured_
};

// Every patch's boundary as a line list over the patch mesh's vertices (shared edges once).
std::vector<uint32_t> patchEdgeIndices(const PatchMesh& mesh);
// The same lines over the raster mesh's vertices (makeRasterMesh gives every triangle corner its
// own vertex, in triangleIndices() order): what ScenePass::setMesh draws the wireframe from.
std::vector<uint32_t> rasterEdgeIndices(const PatchMesh& mesh, std::span<const uint32_t> meshEdges);

}  // namespace luz::view
