#version 450
// luz view's still-camera antialiasing (view/subpixel_sum.h): the scene target, which holds one
// whole subpixel sample of the view, added into the running sum of the samples before it, in the
// order luz render adds them (render/antialiased_image.cpp: sum += image, in float), so the window's
// image is render's bit for bit. The alpha (the emitter mask) is the samples' maximum, as render ORs
// them. Beside the sum, each pixel's least and greatest sample per channel (SampleRange's, in
// render/adaptive_samples.h), from which the view at rest picks the pixels it samples again.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0, rgba32f) uniform readonly image2D sampleImage;
layout(binding = 1, rgba32f) uniform image2D sumImage;
layout(binding = 2, rgba32f) uniform image2D loImage;
layout(binding = 3, rgba32f) uniform image2D hiImage;
layout(push_constant) uniform Push {
    uvec2 size;
    uint first;  // sample 0: the sum starts at it
} pc;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.size))) return;
    const vec4 s = imageLoad(sampleImage, p);
    // A NaN or infinite sample widens its channel's range to everything, as SampleRange::add does.
    const bvec3 bad = bvec3(isnan(s.r) || isinf(s.r), isnan(s.g) || isinf(s.g), isnan(s.b) || isinf(s.b));
    const vec3 inf = vec3(uintBitsToFloat(0x7f800000u));
    const vec3 lo = pc.first != 0u ? s.rgb : min(imageLoad(loImage, p).rgb, s.rgb);
    const vec3 hi = pc.first != 0u ? s.rgb : max(imageLoad(hiImage, p).rgb, s.rgb);
    imageStore(loImage, p, vec4(mix(lo, -inf, bad), 0.0));
    imageStore(hiImage, p, vec4(mix(hi, inf, bad), 0.0));
    if (pc.first != 0u) {
        imageStore(sumImage, p, s);
        return;
    }
    const vec4 sum = imageLoad(sumImage, p);
    imageStore(sumImage, p, vec4(sum.rgb + s.rgb, max(sum.a, s.a)));
}
