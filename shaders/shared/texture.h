// Textures as the Gouraud pass reads them (storage buffers, sampled by hand: lavapipe has no
// descriptor indexing, so no array of samplers), shared by C++ (the CPU twin that averages
// textures over patches) and GLSL (the raster pass's fragment stage).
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

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::TextureRecord) == 16);
static_assert(sizeof(luz::shared::RasterMaterial) == 48);
#endif

#endif
