#version 450
// Compiles shaders/shared/punctual.h as GLSL (ctest shared_punctual_glsl), so the header the GPU
// tracer includes stays valid GLSL as well as C++.
#extension GL_GOOGLE_include_directive : require
#include "shared/punctual.h"

layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Lights { PunctualLightData lights[]; };
layout(std430, binding = 1) writeonly buffer Out { vec4 result[]; };

void main() {
    PunctualLightData light = lights[0];
    LightSample s = punctualLightSample(light, vec3(0.0, 0.0, 1.0));
    float n = highlightExponent(0.1);
    vec3 h = highlightRadiance(vec3(0.9), vec3(0.0, 0.0, 1.0), normalize(vec3(1.0, 0.0, 1.0)), s, n);
    result[0] = vec4(h, s.distance + punctualSpotFactor(0.5, 0.4, 2.0) + punctualRangeWindow(1.0, 2.0));
}
