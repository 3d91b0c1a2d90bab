#version 450
// Gouraud raster pass: linear radiance into a float32 target (no tone mapping); alpha carries the
// emitter mask the exposure needs. The second target is the visibility buffer (shared/raster.h)
// the ray pass starts from (Weghorst, Hooper & Greenberg 1984's item buffer). Textured materials are shown as lightmaps are: the
// interpolated irradiance / pi times the texel's reflectance, plus the texel's emission, so the
// image keeps texture detail finer than the patches (radiosity/patch_textures.h). Sampling follows
// scene/texture_sampler.cpp texel for texel (wrap modes, nearest or bilinear, on linear values).
#extension GL_GOOGLE_include_directive : require
#include "shared/texture.h"

layout(location = 0) in vec3 inRadiance;
layout(location = 1) in float inEmitter;
layout(location = 2) in vec2 inBarycentric;
layout(location = 3) flat in uint inTriangle;
layout(location = 4) in vec2 inBaseUv;
layout(location = 5) in vec2 inEmissiveUv;
layout(location = 6) flat in uint inMaterial;
layout(location = 0) out vec4 outColor;
layout(location = 1) out uvec4 outVisibility;

layout(std430, set = 0, binding = kRasterTexelBinding) readonly buffer Texels { uint texels[]; };
layout(std430, set = 0, binding = kRasterTextureBinding) readonly buffer Records { TextureRecord records[]; };
layout(std430, set = 0, binding = kRasterMaterialBinding) readonly buffer Materials { RasterMaterial materials[]; };

vec3 texel(TextureRecord r, uint x, uint y) {
    const uint v = texels[r.firstTexel + y * r.width + x];
    return vec3(srgbToLinear(v & 255u), srgbToLinear((v >> 8) & 255u), srgbToLinear((v >> 16) & 255u));
}

vec3 sampleTexture(uint index, vec2 uv) {
    const TextureRecord r = records[index];
    const uint ws = r.flags & 3u, wt = (r.flags >> 2) & 3u;
    if (((r.flags >> 4) & 1u) != 0u) {
        const int ix = int(floor(uv.x * float(r.width))), iy = int(floor(uv.y * float(r.height)));
        return texel(r, wrapTexel(ix, r.width, ws), wrapTexel(iy, r.height, wt));
    }
    const float x = uv.x * float(r.width) - 0.5, y = uv.y * float(r.height) - 0.5;
    const float fx = floor(x), fy = floor(y);
    const int ix = int(fx), iy = int(fy);
    const float ax = x - fx, ay = y - fy;
    const uint x0 = wrapTexel(ix, r.width, ws), x1 = wrapTexel(ix + 1, r.width, ws);
    const uint y0 = wrapTexel(iy, r.height, wt), y1 = wrapTexel(iy + 1, r.height, wt);
    return (1.0 - ay) * ((1.0 - ax) * texel(r, x0, y0) + ax * texel(r, x1, y0)) +
           ay * ((1.0 - ax) * texel(r, x0, y1) + ax * texel(r, x1, y1));
}

void main() {
    vec3 radiance = inRadiance;
    if (inMaterial != kNoTexture) {
        const RasterMaterial m = materials[inMaterial];
        const vec3 rho = m.textures.x != kNoTexture ? m.rho.rgb * sampleTexture(m.textures.x, inBaseUv) : m.rho.rgb;
        const vec3 emitted = m.textures.y != kNoTexture ? m.emittedRadiance.rgb * sampleTexture(m.textures.y, inEmissiveUv)
                                                        : m.emittedRadiance.rgb;
        radiance = inRadiance * min(rho, vec3(0.999)) + emitted;
    }
    outColor = vec4(radiance, inEmitter);
    outVisibility = uvec4(inTriangle, floatBitsToUint(inBarycentric.x), floatBitsToUint(inBarycentric.y), 0u);
}
