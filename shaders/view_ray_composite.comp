#version 450
// luz view's reflection pass, last step: each listed pixel's ray tree (whitted.comp's output)
// replaces the Gouraud radiance in the scene target, as render/composite does on the host; the
// alpha (the emitter mask the exposure reads) stays the raster pass's.
#extension GL_GOOGLE_include_directive : require
#include "shared/view_rays.h"

layout(local_size_x = kViewRayGroupSize) in;

layout(binding = kViewCompositeBindingImage, rgba32f) uniform image2D sceneImage;
layout(std430, binding = kViewCompositeBindingList) readonly buffer List { uint list[]; };
layout(std430, binding = kViewCompositeBindingTraced) readonly buffer Traced { vec4 traced[]; };
layout(std430, binding = kViewCompositeBindingCount) readonly buffer Count { ViewRayCount count; };
layout(push_constant) uniform Push { ViewRayPush pc; };

void main() {
    const uint k = gl_GlobalInvocationID.x;
    if (k >= count.listed) return;
    const uint p = list[k];
    const vec4 r = traced[k];
    if (r.a < 0.5) return;  // not traced (a stale list entry)
    const ivec2 xy = ivec2(p % pc.width, p / pc.width);
    imageStore(sceneImage, xy, vec4(r.rgb, imageLoad(sceneImage, xy).a));
}
