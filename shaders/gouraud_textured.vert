#version 450
// Gouraud raster pass (render/raster/gouraud_raster; luz view keeps the untextured gouraud.vert): world-space vertices carrying radiance (or, on textured materials,
// irradiance / pi), interpolated across each patch, and texture coordinates for the fragment
// stage. The vertex buffer holds every triangle's own three corners (vertex 3t + k is corner k of
// triangle t), so the visibility buffer gets the triangle index and barycentrics for free.
#extension GL_GOOGLE_include_directive : require
#include "shared/raster.h"

layout(location = kRasterPositionLocation) in vec3 inPosition;
layout(location = kRasterRadianceLocation) in vec3 inRadiance;
layout(location = kRasterEmitterLocation) in float inEmitter;
layout(location = kRasterBaseUvLocation) in vec2 inBaseUv;
layout(location = kRasterEmissiveUvLocation) in vec2 inEmissiveUv;
layout(location = kRasterMaterialLocation) in uint inMaterial;
layout(location = 0) out vec3 outRadiance;
layout(location = 1) out float outEmitter;
layout(location = 2) out vec2 outBarycentric;  // perspective-correct: the surface point's (u, v)
layout(location = 3) flat out uint outTriangle;
layout(location = 4) out vec2 outBaseUv;
layout(location = 5) out vec2 outEmissiveUv;
layout(location = 6) flat out uint outMaterial;
layout(push_constant) uniform Push { RasterPushConstants pc; };

void main() {
    outRadiance = inRadiance;
    outEmitter = inEmitter;
    const uint corner = uint(gl_VertexIndex) % 3u;
    outBarycentric = vec2(corner == 1u ? 1.0 : 0.0, corner == 2u ? 1.0 : 0.0);
    outTriangle = uint(gl_VertexIndex) / 3u;
    outBaseUv = inBaseUv;
    outEmissiveUv = inEmissiveUv;
    outMaterial = inMaterial;
    gl_Position = pc.clipFromWorld * vec4(inPosition, 1.0);
}
