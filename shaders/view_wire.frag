#version 450
// luz view: patch edges in one colour (linear radiance), alpha 0 (not an emitter).
#extension GL_GOOGLE_include_directive : require
#include "shared/view.h"

layout(location = 0) in vec3 inRadiance;
layout(location = 1) in float inEmitter;
layout(location = 0) out vec4 outColor;
layout(push_constant) uniform Push { layout(offset = 64) WirePushConstants wire; };

void main() { outColor = vec4(wire.color.rgb, 0.0); }
