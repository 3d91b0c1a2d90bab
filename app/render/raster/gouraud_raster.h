// The Gouraud raster pass (GPU): z-buffered triangles whose vertices carry radiance, drawn into a
// float32 offscreen target and read back as linear radiance. Radiosity is view-independent, so
// this pass is all a new camera costs.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "render/image.h"
#include "render/raster/raster_texture_set.h"
#include "render/raster/visibility.h"
#include "scene/scene.h"
#include "scene/texture_pack.h"
#include "vk/buffer.h"
#include "vk/handle.h"
#include "vk/image.h"

namespace luz {

namespace vk {
class Context;
}

struct RasterVertex {
    glm::vec3 position;  // world, metres
    glm::vec3 radiance;  // W / (m^2 sr); textured materials: irradiance / pi (the texel's rho scales it)
    float emitter;       // 1 on emitters
    glm::vec2 baseUv{0.0f};      // base colour texture coordinates (after KHR_texture_transform)
    glm::vec2 emissiveUv{0.0f};  // emissive texture coordinates
    uint32_t material = 0xffffffffu;  // TexturePack::materials entry; 0xffffffff: untextured
};
static_assert(sizeof(RasterVertex) == 48);

// RasterVertex as a graphics pipeline's vertex input (binding 0, per vertex), for every pass that
// draws a RasterMesh (luz render's Gouraud pass, the window's scene pass). The attributes are in
// shader-location order; the untextured shaders read only the first three (position, radiance,
// emitter).
VkVertexInputBindingDescription rasterVertexBinding();
std::span<const VkVertexInputAttributeDescription, 6> rasterVertexAttributes();

// Vertices 3t, 3t + 1, 3t + 2 are the corners of triangle t (the visibility buffer numbers
// triangles by gl_VertexIndex / 3); indices are 0, 1, 2, ...
struct RasterMesh {
    std::vector<RasterVertex> vertices;
    std::vector<uint32_t> indices;  // counter-clockwise front faces
    TexturePack textures;  // for the fragment stage (empty when untextured)
    glm::vec3 background{0.0f};     // radiance where a pixel sees no surface (the sky's L, else 0);
                                    // marked like an emitter, so exposure is set by the surfaces
};



class GouraudRaster {
public:
    GouraudRaster(vk::Context& context, uint32_t width, uint32_t height);

    // Draws `mesh` from `camera` and reads the image back. gpuMilliseconds gets the GPU time of
    // the draw when the device has timestamps.
    // The visibility buffer of the same draw is read back too (visibility()) and kept on the
    // device (visibilityBuffer(), a storage buffer of width x height VisibilitySample).
    ImageRGB render(const RasterMesh& mesh, const Camera& camera, float sceneDiagonal, double* gpuMilliseconds = nullptr);
    // render() in two steps, so that one mesh can be drawn at several subpixel offsets (--spp,
    // render/raster/subpixel.h) without uploading it again: upload() keeps the mesh on the device, draw()
    // samples each pixel at `subpixel` (pixels from its top-left corner; the centre by default).
    void upload(const RasterMesh& mesh);
    ImageRGB draw(const Camera& camera, float sceneDiagonal, double* gpuMilliseconds = nullptr,
                  glm::vec2 subpixel = glm::vec2(0.5f));

    const std::vector<VisibilitySample>& visibility() const { return visibility_; }
    const vk::Buffer& visibilityBuffer() const { return visibilityDevice_; }
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

private:
    vk::Context& context_;
    uint32_t width_, height_;
    vk::Image color_, depth_, visibilityImage_;
    vk::RenderPass renderPass_;
    vk::Framebuffer framebuffer_;
    RasterTextureSet textures_;  // set 0: the textures of the mesh last drawn
    vk::PipelineLayout layout_;
    vk::Pipeline pipeline_;
    vk::Buffer readback_, visibilityReadback_, visibilityDevice_;
    vk::Buffer vertices_, indices_;  // the mesh last uploaded
    uint32_t indexCount_ = 0;
    glm::vec3 background_{0.0f};
    std::vector<VisibilitySample> visibility_;
};

}  // namespace luz
