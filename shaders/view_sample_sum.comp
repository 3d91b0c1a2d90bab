#version 450
// luz view's still-camera antialiasing (view/subpixel_sum.h): the scene target, which holds one
// whole subpixel sample of the view, added into the running sum of the samples before it, in the
// order luz render adds them (render/antialiased_image.cpp: sum += image, in float), so the window's
// image is render's bit for bit. The alpha (the emitter mask) is the samples' maximum, as render ORs
// them.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0, rgba32f) uniform readonly image2D sampleImage;
layout(binding = 1, rgba32f) uniform image2D sumImage;
layout(push_constant) uniform Push {
    uvec2 size;
    uint first;  // sample 0: the sum starts at it
} pc;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.size))) return;
    const vec4 s = imageLoad(sampleImage, p);
    if (pc.first != 0u) {
        imageStore(sumImage, p, s);
        return;
    }
    const vec4 sum = imageLoad(sumImage, p);
    imageStore(sumImage, p, vec4(sum.rgb + s.rgb, max(sum.a, s.a)));
}
