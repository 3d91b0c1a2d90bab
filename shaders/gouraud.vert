#version 450
// Gouraud raster pass: world-space vertices carrying radiance, interpolated across each patch.
// The vertex buffer holds every triangle's own three corners (vertex 3t + k is corner k of
// triangle t), so the visibility buffer gets the triangle index and barycentrics for free.
#extension GL_GOOGLE_include_directive : require
#include "shared/raster.h"

layout(location = kRasterPositionLocation) in vec3 inPosition;
layout(location = kRasterRadianceLocation) in vec3 inRadiance;
layout(location = kRasterEmitterLocation) in float inEmitter;
layout(location = 0) out vec3 outRadiance;
layout(location = 1) out float outEmitter;
layout(location = 2) out vec2 outBarycentric;  // perspective-correct: the surface point's (u, v)
layout(location = 3) flat out uint outTriangle;
layout(push_constant) uniform Push { RasterPushConstants pc; };

void main() {
    outRadiance = inRadiance;
    outEmitter = inEmitter;
    const uint corner = uint(gl_VertexIndex) % 3u;
    outBarycentric = vec2(corner == 1u ? 1.0 : 0.0, corner == 2u ? 1.0 : 0.0);
    outTriangle = uint(gl_VertexIndex) / 3u;
    gl_Position = pc.clipFromWorld * vec4(inPosition, 1.0);
}
