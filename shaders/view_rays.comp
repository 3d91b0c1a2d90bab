#version 450
// luz view's reflection pass, first step: lists the pixels whose visible triangle is specular (the
// scene pass's visibility buffer, an item buffer: Weghorst, Hooper & Greenberg 1984), so the
// Whitted tracer (whitted.comp) walks ray trees only there, every SIMD lane busy. Mode select: one
// invocation per pixel, appended with one atomic per subgroup (neighbouring pixels stay neighbours
// in the list: similar paths through the accelerator). Mode finish: one group turns the count into
// the tracer's indirect dispatch and pads the list's last group with kWhittedNoPixel.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "shared/raster.h"
#include "shared/view_rays.h"

layout(local_size_x = kViewRayGroupSize) in;

layout(std430, binding = kViewRayBindingVisibility) readonly buffer Visibility { uvec4 visibility[]; };
layout(std430, binding = kViewRayBindingSpecular) readonly buffer Specular { uint specular[]; };
layout(std430, binding = kViewRayBindingList) buffer List { uint list[]; };
layout(std430, binding = kViewRayBindingCount) buffer Count { ViewRayCount count; };
layout(push_constant) uniform Push { ViewRayPush pc; };

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (pc.mode == kViewRayFinish) {
        const uint listed = count.listed;
        const uint groups = (listed + kViewRayGroupSize - 1u) / kViewRayGroupSize;
        if (i == 0u) {
            count.groupsX = groups;
            count.groupsY = 1u;
            count.groupsZ = 1u;
        }
        const uint pad = listed + i;
        if (pad < groups * kViewRayGroupSize) list[pad] = kWhittedNoPixel;
        return;
    }
    bool take = false;
    if (i < pc.pixelCount) {
        const uint tri = visibility[i].x;
        take = tri != kVisibilityNone && tri < pc.triangleCount && specular[tri] != 0u;
    }
    const uvec4 ballot = subgroupBallot(take);
    const uint n = subgroupBallotBitCount(ballot);
    if (n == 0u) return;
    uint base = 0u;
    if (subgroupElect()) base = atomicAdd(count.listed, n);
    base = subgroupBroadcastFirst(base);
    if (take) list[base + subgroupBallotExclusiveBitCount(ballot)] = i;
}
