// The textures the textured Gouraud pair samples (shaders/gouraud_textured.frag): descriptor set 0
// of its pipeline, three storage buffers (texels, texture records, materials; shared/texture.h).
// One class for luz render's raster pass (render/raster/gouraud_raster) and luz view's scene pass.
#pragma once

#include "scene/texture_pack.h"
#include "vk/buffer.h"
#include "vk/handle.h"

namespace luz {
namespace vk {
class Context;
}

class RasterTextureSet {
public:
    explicit RasterTextureSet(vk::Context& context);

    // Uploads `pack` and points the set at it (16-byte placeholders when nothing is textured: the
    // bindings must be valid). Not while a command buffer that reads the set is in flight.
    void upload(const TexturePack& pack);
    // Rewrites the material records in place (the pack last uploaded, with new factors: luz view's
    // emitter sliders scale L_e); the texels and the set stay. Same rule while in flight.
    void uploadMaterials(const TexturePack& pack);

    VkDescriptorSetLayout layout() const { return layout_; }
    const VkDescriptorSet* set() const { return &set_; }

private:
    vk::Context& context_;
    vk::DescriptorSetLayout layout_;
    vk::DescriptorPool pool_;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    vk::Buffer buffers_[3];  // texels, records, materials
};

}  // namespace luz
