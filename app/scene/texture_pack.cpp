// Texture packing and CPU lookups on the packed texels (see texture_pack.h).
#include "scene/texture_pack.h"

#include <algorithm>
#include <cmath>

#include "core/log.h"
#include "core/strings.h"
#include "shared/texture.h"

namespace luz {
namespace {

constexpr size_t kMaxTexels = (size_t(128) << 20) / 4;  // one storage buffer (lavapipe's range)

// Box-filters an sRGB-encoded image to half size per axis (odd sides round up), in linear light.
TextureImage halve(const TextureImage& in) {
    TextureImage out;
    out.width = std::max(1u, (in.width + 1) / 2);
    out.height = std::max(1u, (in.height + 1) / 2);
    out.rgba.resize(size_t(out.width) * out.height * 4);
    auto encode = [](float x) {
        const float c = x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
        return uint8_t(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
    };
    for (uint32_t y = 0; y < out.height; ++y)
        for (uint32_t x = 0; x < out.width; ++x)
            for (int c = 0; c < 4; ++c) {
                float sum = 0.0f;
                int n = 0;
                for (uint32_t dy = 0; dy < 2; ++dy)
                    for (uint32_t dx = 0; dx < 2; ++dx) {
                        const uint32_t sx = std::min(in.width - 1, 2 * x + dx), sy = std::min(in.height - 1, 2 * y + dy);
                        const uint8_t v = in.rgba[4 * (size_t(sy) * in.width + sx) + size_t(c)];
                        sum += c == 3 ? float(v) / 255.0f : shared::srgbToLinear(v);
                        ++n;
                    }
                const float mean = sum / float(n);
                out.rgba[4 * (size_t(y) * out.width + x) + size_t(c)] =
                    c == 3 ? uint8_t(std::lround(mean * 255.0f)) : encode(mean);
            }
    return out;
}

uint32_t wrapCode(TextureWrap w) {
    return w == TextureWrap::clampToEdge ? shared::kWrapClamp
                                         : w == TextureWrap::mirroredRepeat ? shared::kWrapMirror : shared::kWrapRepeat;
}

shared::TextureRecord recordAt(const TexturePack& pack, uint32_t texture) {
    const glm::uvec4 r = pack.records[texture];
    return {r.x, r.y, r.z, r.w};
}

glm::vec3 sample(const TexturePack& pack, uint32_t texture, glm::vec2 uv) {
    const shared::TexelFootprint f = shared::texelFootprint(recordAt(pack, texture), uv);
    auto at = [&](uint32_t i) { return shared::unpackTexel(pack.texels[i]); };
    return shared::blendTexels(f, at(f.index.x), at(f.index.y), at(f.index.z), at(f.index.w));
}

}  // namespace

TexturePack makeTexturePack(const Scene& scene) {
    TexturePack out;
    if (std::none_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) { return m.textured(); }))
        return out;
    std::vector<TextureImage> images;  // the halved copies (none unless needed)
    size_t total = 0;
    for (const TextureImage& image : scene.images) total += size_t(image.width) * image.height;
    std::vector<const TextureImage*> use;
    for (const TextureImage& image : scene.images) use.push_back(&image);
    int halvings = 0;
    while (total > kMaxTexels) {  // rare: more than 32 Mtexels of textures
        std::vector<TextureImage> next;  // halved from `use`, which may point into `images`
        next.reserve(use.size());
        total = 0;
        for (const TextureImage* image : use) {
            next.push_back(image->rgba.empty() ? TextureImage{} : halve(*image));
            total += size_t(next.back().width) * next.back().height;
        }
        images = std::move(next);
        use.clear();
        for (const TextureImage& image : images) use.push_back(&image);
        ++halvings;
    }
    if (halvings)
        log::warn(strf("textures shown at 1/%d resolution in the image (the raster pass holds 32 Mtexels); patch "
                       "means use the full resolution", 1 << halvings));
    std::vector<uint32_t> firstTexel(use.size());
    for (size_t i = 0; i < use.size(); ++i) {
        firstTexel[i] = uint32_t(out.texels.size());
        const TextureImage& image = *use[i];
        for (size_t t = 0; t < size_t(image.width) * image.height; ++t) {
            const uint8_t* p = &image.rgba[4 * t];
            out.texels.push_back(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24);
        }
    }
    for (const Texture& t : scene.textures) {
        const bool ok = t.image < use.size() && !use[t.image]->rgba.empty();
        out.records.push_back(ok ? glm::uvec4(firstTexel[t.image], use[t.image]->width, use[t.image]->height,
                                              wrapCode(t.wrapS) | wrapCode(t.wrapT) << 2 | (t.nearest ? 16u : 0u))
                                 : glm::uvec4(0u, 1u, 1u, 0u));
    }
    for (const Material& m : scene.materials) {
        out.materials.push_back(glm::vec4(m.rho, 0.0f));
        out.materials.push_back(glm::vec4(m.emittedRadiance, 0.0f));
        const uint32_t base = m.baseColorTexture.used() ? uint32_t(m.baseColorTexture.texture) : shared::kNoTexture;
        const uint32_t emissive = m.emissiveTexture.used() ? uint32_t(m.emissiveTexture.texture) : shared::kNoTexture;
        out.materials.push_back(glm::uintBitsToFloat(glm::uvec4(base, emissive, 0u, 0u)));
    }
    return out;
}

glm::vec3 texturedRadiance(const TexturePack& pack, uint32_t material, glm::vec2 baseUv, glm::vec2 emissiveUv,
                           glm::vec3 irradianceOverPi) {
    const glm::vec4* m = &pack.materials[3 * size_t(material)];
    const shared::RasterMaterial rm{m[0], m[1], glm::floatBitsToUint(m[2])};
    const glm::vec3 base = rm.textures.x != shared::kNoTexture ? sample(pack, rm.textures.x, baseUv) : glm::vec3(1.0f);
    const glm::vec3 emissive =
        rm.textures.y != shared::kNoTexture ? sample(pack, rm.textures.y, emissiveUv) : glm::vec3(1.0f);
    return shared::texturedRadiance(rm, base, emissive, irradianceOverPi);
}

}  // namespace luz
