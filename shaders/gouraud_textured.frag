#version 450
// Gouraud raster pass: linear radiance into a float32 target (no tone mapping); alpha carries the
// emitter mask the exposure needs. The second target is the visibility buffer (shared/raster.h)
// the ray pass starts from (Weghorst, Hooper & Greenberg 1984's item buffer). Textured materials are shown as lightmaps are: the
// interpolated irradiance / pi times the texel's reflectance, plus the texel's emission, so the
// image keeps texture detail finer than the patches (radiosity/mesh/patch_textures.h). Sampling is shared/texture.h's
// (wrap modes, nearest or bilinear, on linear values), as scene/texture_sampler.cpp's on the CPU.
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

vec3 sampleTexture(uint index, vec2 uv) {
    const TexelFootprint f = texelFootprint(records[index], uv);
    return blendTexels(f, unpackTexel(texels[f.index.x]), unpackTexel(texels[f.index.y]), unpackTexel(texels[f.index.z]),
                       unpackTexel(texels[f.index.w]));
}

void main() {
    vec3 radiance = inRadiance;
    if (inMaterial != kNoTexture) {
        const RasterMaterial m = materials[inMaterial];
        const vec3 base = m.textures.x != kNoTexture ? sampleTexture(m.textures.x, inBaseUv) : vec3(1.0);
        const vec3 emissive = m.textures.y != kNoTexture ? sampleTexture(m.textures.y, inEmissiveUv) : vec3(1.0);
        radiance = texturedRadiance(m, base, emissive, inRadiance);
    }
    outColor = vec4(radiance, inEmitter);
    outVisibility = uvec4(inTriangle, floatBitsToUint(inBarycentric.x), floatBitsToUint(inBarycentric.y), 0u);
}
