#version 450
// luz view's reflection pass, the steps around the tracer (whitted.comp, Whitted 1980):
// select lists the pixels whose visible triangle (the scene pass's visibility buffer, an item
// buffer: Weghorst, Hooper & Greenberg 1984) is specular and that this frame's phase of the
// interleaved pattern asks for (shared/view_rays.h), one atomic per subgroup so neighbouring
// pixels stay neighbours in the list (similar paths through the accelerator); finish turns the
// count into the tracer's indirect dispatch and pads the last group with kWhittedNoPixel;
// scatter stores each traced tree in the per-pixel cache, stamped with the epoch.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "shared/raster.h"
#include "shared/view_rays.h"

layout(local_size_x = kViewRayGroupSize) in;

layout(std430, binding = kViewRayBindingVisibility) readonly buffer Visibility { uvec4 visibility[]; };
layout(std430, binding = kViewRayBindingSpecular) readonly buffer Specular { uint specular[]; };
layout(std430, binding = kViewRayBindingList) buffer List { uint list[]; };
layout(std430, binding = kViewRayBindingCount) buffer Count { ViewRayCount count; };
layout(std430, binding = kViewRayBindingCache) buffer Cache { vec4 cache[]; };
layout(std430, binding = kViewRayBindingTraced) readonly buffer Traced { vec4 traced[]; };
layout(std430, binding = kViewRayBindingShown) writeonly buffer Shown { uint shown[]; };
layout(push_constant) uniform Push { ViewRayPush pc; };

void finish(uint i) {
    const uint listed = count.listed;
    const uint groups = (listed + kViewRayGroupSize - 1u) / kViewRayGroupSize;
    if (i == 0u) {
        count.groupsX = groups;
        count.groupsY = 1u;
        count.groupsZ = 1u;
        count.compositeX = (count.specular + kViewRayGroupSize - 1u) / kViewRayGroupSize;
        count.compositeY = 1u;
        count.compositeZ = 1u;
    }
    const uint pad = listed + i;
    if (pad < groups * kViewRayGroupSize) list[pad] = kWhittedNoPixel;
}

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (pc.mode == kViewRayFinish) {
        finish(i);
        return;
    }
    if (pc.mode == kViewRayScatter) {
        if (i >= count.listed) return;
        const vec4 r = traced[i];
        if (r.a > 0.5) cache[list[i]] = vec4(r.rgb, float(pc.epoch));
        return;
    }
    // Select: one invocation per pixel; every specular pixel (every visible one with allPixels)
    // goes to Shown (the composite's list), those this frame's phase asks for and not traced in
    // this epoch to List (the tracer's). With onlyListed one invocation per cell of the phase, and
    // List only: a 1/stride^2 of the work at rest, where Shown is not needed.
    uint p = i;
    bool inImage = p < pc.pixelCount;
    if (pc.onlyListed != 0u) {
        const uint x = (i % pc.cellsX) * pc.stride + pc.phase % pc.stride;
        const uint y = (i / pc.cellsX) * pc.stride + pc.phase / pc.stride;
        p = y * pc.width + x;
        inImage = i < pc.cellCount && x < pc.width && y < pc.height;
    }
    bool isSpecular = false, take = false;
    if (inImage) {
        const uint tri = visibility[p].x;
        if (tri != kVisibilityNone && tri < pc.triangleCount && (specular[tri] != 0u || pc.allPixels != 0u)) {
            isSpecular = true;
            const uint x = p % pc.width, y = p / pc.width;
            const bool phase = (y % pc.stride) * pc.stride + x % pc.stride == pc.phase;
            take = phase && cache[p].a != float(pc.epoch);
        }
    }
    uint base = 0u;
    if (pc.onlyListed == 0u) {
        const uvec4 all = subgroupBallot(isSpecular);
        const uint n = subgroupBallotBitCount(all);
        if (n == 0u) return;
        if (subgroupElect()) base = atomicAdd(count.specular, n);
        base = subgroupBroadcastFirst(base);
        if (isSpecular) shown[base + subgroupBallotExclusiveBitCount(all)] = p;
    }
    const uvec4 ballot = subgroupBallot(take);
    const uint m = subgroupBallotBitCount(ballot);
    if (m == 0u) return;
    if (subgroupElect()) base = atomicAdd(count.listed, m);
    base = subgroupBroadcastFirst(base);
    if (take) list[base + subgroupBallotExclusiveBitCount(ballot)] = p;
}
