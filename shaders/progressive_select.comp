#version 450
// Progressive refinement, step 1 (Cohen et al. 1988): choose the shooter, the patch with the most
// unshot power, by a one-workgroup reduction (ties go to the lowest index, so it is
// deterministic); take its unshot radiosity as the shot and zero it; record the unshot power.
// LUZ_F64: radiosity and unshot radiosity are stored in double precision.
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

#ifdef LUZ_F64
#define REAL double
#define REAL3 dvec3
#define REAL4 dvec4
#else
#define REAL float
#define REAL3 vec3
#define REAL4 vec4
#endif

layout(local_size_x = kSelectWorkgroupSize) in;
layout(std430, binding = kShootBindingPatches) readonly buffer Patches { PatchGpu patches[]; };
layout(std430, binding = kShootBindingUnshot) buffer Unshot { REAL4 unshot[]; };
layout(std430, binding = kShootBindingState) buffer State { ShotState state; };
layout(push_constant) uniform Push { ShootPush pc; };

shared float bestPower[kSelectWorkgroupSize];
shared uint bestIndex[kSelectWorkgroupSize];
shared REAL totalPower[kSelectWorkgroupSize];

void main() {
    uint lane = gl_LocalInvocationID.x;
    float best = -1.0;
    uint index = 0xFFFFFFFFu;
    REAL total = REAL(0);
    for (uint i = lane; i < pc.n; i += kSelectWorkgroupSize) {
        REAL4 u = unshot[i];
        // By magnitude: adaptive subdivision's corrections can make unshot radiosity negative
        // (element_split.h), and that is light to shoot too.
        REAL exact = (abs(u.x) + abs(u.y) + abs(u.z)) * REAL(patches[i].centreArea.w);
        float power = float(exact);
        total += exact;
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
        // The stop test on the device, shot by shot: however many shots a submission holds, the
        // solve stops at the same shot, so the result does not depend on the batching.
        uint s = bestIndex[0];
        state.unshotPower = float(totalPower[0]);
        bool stop = s >= pc.n || float(totalPower[0]) < pc.stopPower || state.shots >= pc.maxShots || !(bestPower[0] > 0.0);
        if (stop) {
            state.shooter = pc.n;
            state.shot = vec4(0.0);
        } else {
            state.shooter = s;
            state.shot = vec4(unshot[s]);
            unshot[s] = REAL4(0);
            state.shots += 1u;
        }
    }
}
