#version 450
// Progressive refinement, step 1 (Cohen et al. 1988): choose the shooter, the patch with the most
// unshot power, by a one-workgroup reduction (ties go to the lowest index, so it is
// deterministic); take its unshot radiosity as the shot and zero it; record the unshot power.
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

layout(local_size_x = kSelectWorkgroupSize) in;
layout(std430, binding = kShootBindingPatches) readonly buffer Patches { PatchGpu patches[]; };
layout(std430, binding = kShootBindingUnshot) buffer Unshot { vec4 unshot[]; };
layout(std430, binding = kShootBindingState) buffer State { ShotState state; };
layout(push_constant) uniform Push { ShootPush pc; };

shared float bestPower[kSelectWorkgroupSize];
shared uint bestIndex[kSelectWorkgroupSize];
shared float totalPower[kSelectWorkgroupSize];

void main() {
    uint lane = gl_LocalInvocationID.x;
    float best = -1.0;
    uint index = 0xFFFFFFFFu;
    float total = 0.0;
    for (uint i = lane; i < pc.n; i += kSelectWorkgroupSize) {
        vec4 u = unshot[i];
        float power = (u.x + u.y + u.z) * patches[i].centreArea.w;
        total += power;
        if (power > best) { best = power; index = i; }
    }
    bestPower[lane] = best;
    bestIndex[lane] = index;
    totalPower[lane] = total;
    barrier();
    for (uint stride = kSelectWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) {
            float p = bestPower[lane + stride];
            uint k = bestIndex[lane + stride];
            if (p > bestPower[lane] || (p == bestPower[lane] && k < bestIndex[lane])) {
                bestPower[lane] = p;
                bestIndex[lane] = k;
            }
            totalPower[lane] += totalPower[lane + stride];
        }
        barrier();
    }
    if (lane == 0u) {
        uint s = bestIndex[0];
        state.shooter = s;
        state.unshotPower = totalPower[0];
        state.shot = s < pc.n ? unshot[s] : vec4(0.0);
        if (s < pc.n) unshot[s] = vec4(0.0);
        state.shots += 1u;
    }
}
