// Textures as the Gouraud pass and the ray pass read them (storage buffers, sampled by hand:
// lavapipe has no descriptor indexing, so no array of samplers), shared by C++ (the CPU tracer,
// scene/texture_pack) and GLSL (the raster pass's fragment stage, whitted.comp). GLSL cannot pass
// buffers to functions, so the shared part stops at which texels and with what weights
// (texelFootprint); each caller fetches the four texels from its own buffer and blends them.
#ifndef LUZ_SHARED_TEXTURE_H
#define LUZ_SHARED_TEXTURE_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// Descriptor bindings of the raster pass's texture set (set 0).
const uint kRasterTexelBinding = 0u;     // uint[]: RGBA8 texels (sRGB-encoded), R in the low byte
const uint kRasterTextureBinding = 1u;   // TextureRecord[]
const uint kRasterMaterialBinding = 2u;  // RasterMaterial[]

const uint kWrapRepeat = 0u;
const uint kWrapClamp = 1u;
const uint kWrapMirror = 2u;
const uint kNoTexture = 0xffffffffu;

struct TextureRecord {
    uint firstTexel;  // into the texel buffer
    uint width;
    uint height;
    uint flags;       // wrapS | wrapT << 2 | nearest << 4
};

// Per material: which textures, and the factors they scale. Untextured materials never read it.
struct RasterMaterial {
    vec4 rho;               // rgb: diffuse reflectance factor (luz's rho from baseColorFactor)
    vec4 emittedRadiance;   // rgb: L_e factor (emissiveFactor * strength)
    uvec4 textures;         // x: base colour texture, y: emissive texture (kNoTexture: none)
};

// Texel index along one axis under a glTF wrap mode.
LUZ_FN uint wrapTexel(int i, uint size, uint mode) {
    const int n = int(size);
    if (mode == kWrapClamp) return uint(i < 0 ? 0 : (i >= n ? n - 1 : i));
    if (mode == kWrapMirror) {
        int k = ((i % (2 * n)) + 2 * n) % (2 * n);
        return uint(k < n ? k : 2 * n - 1 - k);
    }
    return uint(((i % n) + n) % n);
}

// sRGB transfer function inverse (IEC 61966-2-1), on an 8-bit code.
LUZ_FN float srgbToLinear(uint code) {
    const float c = float(code) / 255.0f;
    return c <= 0.04045f ? c / 12.92f : pow((c + 0.055f) / 1.055f, 2.4f);
}

// Linear RGB of one packed texel (R in the low byte, sRGB-encoded).
LUZ_FN vec3 unpackTexel(uint v) {
    return vec3(srgbToLinear(v & 255u), srgbToLinear((v >> 8) & 255u), srgbToLinear((v >> 16) & 255u));
}

// The texels a lookup at uv blends, as indices into the texel buffer (x: (x0, y0), y: (x1, y0),
// z: (x0, y1), w: (x1, y1)), and the bilinear weights along x and y. Texel centres lie at
// (i + 0.5) / size (glTF / Vulkan); nearest filtering gives four equal indices and weights 0.
struct TexelFootprint {
    uvec4 index;
    vec2 weight;
};

LUZ_FN TexelFootprint texelFootprint(TextureRecord r, vec2 uv) {
    const uint ws = r.flags & 3u, wt = (r.flags >> 2) & 3u;
    TexelFootprint f;
    if (((r.flags >> 4) & 1u) != 0u) {
        const int ix = int(floor(uv.x * float(r.width))), iy = int(floor(uv.y * float(r.height)));
        const uint i = r.firstTexel + wrapTexel(iy, r.height, wt) * r.width + wrapTexel(ix, r.width, ws);
        f.index = uvec4(i, i, i, i);
        f.weight = vec2(0.0f, 0.0f);
        return f;
    }
    const float x = uv.x * float(r.width) - 0.5f, y = uv.y * float(r.height) - 0.5f;
    const float fx = floor(x), fy = floor(y);
    const int ix = int(fx), iy = int(fy);
    const uint x0 = wrapTexel(ix, r.width, ws), x1 = wrapTexel(ix + 1, r.width, ws);
    const uint y0 = r.firstTexel + wrapTexel(iy, r.height, wt) * r.width;
    const uint y1 = r.firstTexel + wrapTexel(iy + 1, r.height, wt) * r.width;
    f.index = uvec4(y0 + x0, y0 + x1, y1 + x0, y1 + x1);
    f.weight = vec2(x - fx, y - fy);
    return f;
}

LUZ_FN vec3 blendTexels(TexelFootprint f, vec3 t00, vec3 t10, vec3 t01, vec3 t11) {
    const float ax = f.weight.x, ay = f.weight.y;
    return (1.0f - ay) * ((1.0f - ax) * t00 + ax * t10) + ay * ((1.0f - ax) * t01 + ax * t11);
}

// What a textured surface shows (a lightmap): irradiance / pi (interpolated from the patches) times
// the texel's reflectance, plus the texel's emission. baseTexel / emissiveTexel: the sampled texels
// (1 where the material has no such texture). rho is capped as the patch means are (materials.h).
LUZ_FN vec3 texturedRadiance(RasterMaterial m, vec3 baseTexel, vec3 emissiveTexel, vec3 irradianceOverPi) {
    return irradianceOverPi * min(vec3(m.rho) * baseTexel, vec3(0.999f)) + vec3(m.emittedRadiance) * emissiveTexel;
}

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::TextureRecord) == 16);
static_assert(sizeof(luz::shared::RasterMaterial) == 48);
#endif

#endif
