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
    const Texture& texture = scene.textures[size_t(textureIndex)];
    const TextureImage& image = scene.images[texture.image];
    const uint32_t ws = wrapMode(texture.wrapS), wt = wrapMode(texture.wrapT);
    // Texel centres at (i + 0.5) / size (glTF / Vulkan unnormalised coordinates).
    const float x = uv.x * float(image.width) - 0.5f, y = uv.y * float(image.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    if (texture.nearest) {
        const int ix = int(std::floor(uv.x * float(image.width))), iy = int(std::floor(uv.y * float(image.height)));
        return texel(image, shared::wrapTexel(ix, image.width, ws), shared::wrapTexel(iy, image.height, wt));
    }
    const int ix = int(fx), iy = int(fy);
    const float ax = x - fx, ay = y - fy;
    const uint32_t x0 = shared::wrapTexel(ix, image.width, ws), x1 = shared::wrapTexel(ix + 1, image.width, ws);
    const uint32_t y0 = shared::wrapTexel(iy, image.height, wt), y1 = shared::wrapTexel(iy + 1, image.height, wt);
    return (1.0f - ay) * ((1.0f - ax) * texel(image, x0, y0) + ax * texel(image, x1, y0)) +
           ay * ((1.0f - ax) * texel(image, x0, y1) + ax * texel(image, x1, y1));
}

glm::vec3 textureMean(const Scene& scene, int textureIndex) {
    const TextureImage& image = scene.images[scene.textures[size_t(textureIndex)].image];
    glm::dvec3 sum(0.0);
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) sum += glm::dvec3(texel(image, x, y));
    return glm::vec3(sum / double(std::max<size_t>(1, size_t(image.width) * image.height)));
}

}  // namespace luz
