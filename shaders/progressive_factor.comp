#version 450
// Progressive refinement, the receiver factors of a shot (for patches and for elements): F_ji of
// every receiver j by radiosity/solve/shooting/shooting.cpp's rule (shared/receiver_factor.h: the closed form
// from j's centre times the hemicube's visibility, Baum, Rushmeier & Winget 1989), at most
// min(1, A_i / A_j) since F_ij <= 1, and each workgroup's sums of A_j F_ji and of the hemicube's
// F_ij, from which the distribution (shared/shot_scale.h) makes the shot conserve energy.
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = kFactorShooters) readonly buffer Shooters { PatchGpu shooters[]; };
layout(std430, binding = kFactorReceivers) readonly buffer Receivers { PatchGpu receivers[]; };
layout(std430, binding = kFactorPolygons) readonly buffer Polygons { PolygonGpu polygons[]; };
layout(std430, binding = kFactorState) readonly buffer State { ShotState state; };
layout(std430, binding = kFactorRow) readonly buffer Row { uint row[]; };
layout(std430, binding = kFactorCoverage) readonly buffer Coverage { uint coverage[]; };
layout(std430, binding = kFactorFirst) readonly buffer First { uint first[]; };
layout(std430, binding = kFactorOut) writeonly buffer Factor { float factor[]; };
layout(std430, binding = kFactorPartialsOut) writeonly buffer Partials { vec2 partials[]; };
layout(push_constant) uniform Push { FactorPush pc; };

#include "shared/receiver_factor.h"

shared vec2 sums[kDistributeWorkgroupSize];

void main() {
    uint j = gl_GlobalInvocationID.x, lane = gl_LocalInvocationID.x;
    uint s = state.shooter;
    float value = 0.0, seen = 0.0, area = 0.0;
    bool own = (pc.flags & kFactorElements) != 0u ? (s < pc.shooters && j >= first[s] && j < first[s + 1u]) : j == s;
    if (j < pc.receivers && s < pc.shooters && !own) {
        uint k = pc.rowStride * s + j;
        float f = float(row[k]) * pc.rowUnit;
        area = receivers[j].centreArea.w;
        if ((pc.flags & kFactorRowIsReceiverFactor) != 0u) {
            value = max(f, 0.0);
        } else {
            value = cappedReceiverFactor(shooters[s], receivers[j], f, float(coverage[k]) * pc.rowUnit);
            seen = f;
        }
    }
    if (j < pc.receivers) factor[j] = value;
    sums[lane] = vec2(area * value, seen);
    barrier();
    for (uint stride = kDistributeWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) sums[lane] += sums[lane + stride];
        barrier();
    }
    if (lane == 0u) partials[gl_WorkGroupID.x] = sums[0];
}
