#version 450
// Gouraud raster pass: world-space vertices carrying radiance, interpolated across each patch.
#extension GL_GOOGLE_include_directive : require
#include "shared/raster.h"

layout(location = kRasterPositionLocation) in vec3 inPosition;
layout(location = kRasterRadianceLocation) in vec3 inRadiance;
layout(location = kRasterEmitterLocation) in float inEmitter;
layout(location = 0) out vec3 outRadiance;
layout(location = 1) out float outEmitter;
layout(push_constant) uniform Push { RasterPushConstants pc; };

void main() {
    outRadiance = inRadiance;
    outEmitter = inEmitter;
    gl_Position = pc.clipFromWorld * vec4(inPosition, 1.0);
}
