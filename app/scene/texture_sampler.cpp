// CPU texture sampling (see texture_sampler.h).
#include "scene/texture_sampler.h"

#include <array>
#include <cmath>

#include "shared/texture.h"

namespace luz {
namespace {

const std::array<float, 256>& decodeTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (uint32_t i = 0; i < 256; ++i) t[i] = shared::srgbToLinear(i);
        return t;
    }();
    return table;
}

uint32_t wrapMode(TextureWrap w) {
    return w == TextureWrap::clampToEdge ? shared::kWrapClamp
                                         : w == TextureWrap::mirroredRepeat ? shared::kWrapMirror : shared::kWrapRepeat;
}

glm::vec3 texel(const TextureImage& image, uint32_t x, uint32_t y) {
    const auto& t = decodeTable();
    const uint8_t* p = &image.rgba[4 * (size_t(y) * image.width + x)];
    return {t[p[0]], t[p[1]], t[p[2]]};
}

}  // namespace

glm::vec3 sampleTexture(const Scene& scene, int textureIndex, glm::vec2 uv) {
    // The footprint arithmetic is the shaders' (shared/texture.h), on a record over this image alone.
    const Texture& texture = scene.textures[size_t(textureIndex)];
    const TextureImage& image = scene.images[texture.image];
    const shared::TextureRecord record{0u, image.width, image.height,
                                       wrapMode(texture.wrapS) | wrapMode(texture.wrapT) << 2 | (texture.nearest ? 16u : 0u)};
    const shared::TexelFootprint f = shared::texelFootprint(record, uv);
    auto at = [&](uint32_t i) { return texel(image, i % image.width, i / image.width); };
    return shared::blendTexels(f, at(f.index.x), at(f.index.y), at(f.index.z), at(f.index.w));
}

glm::vec3 textureMean(const Scene& scene, int textureIndex) {
    const TextureImage& image = scene.images[scene.textures[size_t(textureIndex)].image];
    glm::dvec3 sum(0.0);
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) sum += glm::dvec3(texel(image, x, y));
    return glm::vec3(sum / double(std::max<size_t>(1, size_t(image.width) * image.height)));
}

}  // namespace luz
