#version 450
// luz view: the scene target's linear radiance, exposed and tone mapped as render/output/tonemap.cpp does
// for the PNG (clamp to [0, 1], sRGB transfer function), one texel per pixel.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#include "shared/view.h"

layout(binding = kPresentImageBinding) uniform texture2D sceneImage;
layout(push_constant) uniform Push { PresentPushConstants pc; };
layout(location = 0) out vec4 outColor;

float srgbEncode(float x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055; }

void main() {
    const vec3 radiance = texelFetch(sceneImage, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 c = clamp(radiance * pc.exposure, 0.0, 1.0);
    if (pc.encodeSrgb != 0u) c = vec3(srgbEncode(c.r), srgbEncode(c.g), srgbEncode(c.b));
    outColor = vec4(c, 1.0);
}
