// The scene's textures packed for the device (one texel buffer, per-texture records, per-material
// factors; layouts in shaders/shared/texture.h), and the lookups the CPU tracer makes on the same
// packed data, so the raster pass, the GPU ray pass and the CPU ray pass show the same texels.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace luz {

struct TexturePack {
    std::vector<uint32_t> texels;     // RGBA8, sRGB-encoded, R in the low byte
    std::vector<glm::uvec4> records;  // shared::TextureRecord: first texel, width, height, flags
    std::vector<glm::vec4> materials; // shared::RasterMaterial, 3 vec4s each (rho, L_e, texture ids)
    bool empty() const { return materials.empty(); }
};

// Every texture a material uses (empty when no material is textured), each image halved until
// all fit the 128 MiB a storage buffer may hold on lavapipe (with one warning).
TexturePack makeTexturePack(const Scene& scene);

// What a point of a textured material shows, as the shaders compute it (shared/texture.h):
// irradianceOverPi x the texel's reflectance + the texel's emission.
glm::vec3 texturedRadiance(const TexturePack& pack, uint32_t material, glm::vec2 baseUv, glm::vec2 emissiveUv,
                           glm::vec3 irradianceOverPi);

}  // namespace luz
