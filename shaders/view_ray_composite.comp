#version 450
// luz view's reflection pass, last step: every specular pixel's ray tree replaces the Gouraud
// radiance in the scene target, as render/composite does on the host; the alpha (the emitter
// mask the exposure reads) stays the raster pass's. One invocation per pixel of select's Shown
// list (the specular ones; every visible one with allPixels). The tree is the pixel's own when traced in
// this epoch; else, while the view moves, the one of its block's cell traced this frame (the
// interleaved pattern of shared/view_rays.h at 1/stride resolution); else its last one.
#extension GL_GOOGLE_include_directive : require
#include "shared/raster.h"
#include "shared/view_rays.h"

layout(local_size_x = kViewRayGroupSize) in;

layout(binding = kViewCompositeBindingImage, rgba32f) uniform image2D sceneImage;
layout(std430, binding = kViewRayBindingVisibility + 1u) readonly buffer Visibility { uvec4 visibility[]; };
layout(std430, binding = kViewRayBindingSpecular + 1u) readonly buffer Specular { uint specular[]; };
layout(std430, binding = kViewRayBindingCount + 1u) readonly buffer Count { ViewRayCount count; };
layout(std430, binding = kViewRayBindingCache + 1u) readonly buffer Cache { vec4 cache[]; };
layout(std430, binding = kViewRayBindingShown + 1u) readonly buffer Shown { uint shown[]; };
layout(std430, binding = kViewRayBindingList + 1u) readonly buffer List { uint list[]; };
layout(std430, binding = kViewRayBindingTraced + 1u) readonly buffer Traced { vec4 traced[]; };
layout(push_constant) uniform Push { ViewRayPush pc; };

void main() {
    const uint k = gl_GlobalInvocationID.x;
    if (pc.onlyListed != 0u) {
        // At rest, the target already holds the Gouraud image and every tree traced before in this
        // view: only this frame's are written (one invocation per entry of the tracer's list).
        if (k >= count.listed) return;
        const vec4 r = traced[k];
        if (r.a < 0.5) return;
        const ivec2 at = ivec2(list[k] % pc.width, list[k] / pc.width);
        imageStore(sceneImage, at, vec4(r.rgb, imageLoad(sceneImage, at).a));
        return;
    }
    if (k >= count.specular) return;
    const uint p = shown[k];
    const float epoch = float(pc.epoch);
    const uint x = p % pc.width, y = p / pc.width;
    vec4 tree = cache[p];
    // A diffuse pixel (allPixels) never borrows a neighbour's tree: its Gouraud value stays
    // until its own is traced for this view.
    if (specular[visibility[p].x] == 0u && tree.a != epoch) return;
    if (tree.a != epoch) {
        const uint cx = min(x - x % pc.stride + pc.phase % pc.stride, pc.width - 1u);
        const uint cy = min(y - y % pc.stride + pc.phase / pc.stride, pc.height - 1u);
        const vec4 cell = cache[cy * pc.width + cx];
        if (cell.a == epoch) tree = cell;
    }
    if (tree.a == 0.0) return;  // never traced (a new cache): the Gouraud value stays
    const ivec2 xy = ivec2(x, y);
    imageStore(sceneImage, xy, vec4(tree.rgb, imageLoad(sceneImage, xy).a));
}
