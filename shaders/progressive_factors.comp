#version 450
// Progressive refinement with every shooter's row in the device cache: the receiver factors of
// all of a shooter's shots at once (they depend on geometry only), one workgroup per shooter.
// Each row is progressive_factor.comp's per-shot factors (radiosity/solve/shooting/shooting.cpp's rule: the
// closed form from each receiver to the shooter times the hemicube's visibility, Baum, Rushmeier
// & Winget 1989, at most min(1, A_i / A_j)), then scaled so the row delivers what the shooter's
// hemicube sees and capped again (shared/shot_scale.h; radiosity/solve/shooting/shooting.cpp, conserveShot), and
// the shooter's landing fraction, sum_j A_j F_ji / A_i after it, as the CPU's stepper takes it
// (ambient.h). progressive_shoot.comp then reads the rows as they are. For patches and for
// patches over elements (kFactorElements: the shooter's own elements get nothing). With mirrors
// and glass (kFactorThroughSpecular), the closed forms and the scale take each row's direct part,
// and its specular part is added by reciprocity after them, as radiosity/solve/radiosity_cpu.cpp's
// extendedShootingRow does. kFactorShotRow: one row alone, the shot's (a hemicube drawn inside the
// shot where the rows do not all fit the cache), for patches and for patches over elements.
// Batched patch rows take the column bound between the direct part and the rest: kFactorDirectOnly,
// then shot_balance.comp, then kFactorFinish (shooter_factors_gpu.cpp).
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = kFactorShooters) readonly buffer Shooters { PatchGpu shooters[]; };
layout(std430, binding = kFactorReceivers) readonly buffer Receivers { PatchGpu receivers[]; };
layout(std430, binding = kFactorPolygons) readonly buffer Polygons { PolygonGpu polygons[]; };
layout(std430, binding = kFactorRow) readonly buffer Row { uint row[]; };            // shooters x receivers
layout(std430, binding = kFactorCoverage) readonly buffer Coverage { uint coverage[]; };
layout(std430, binding = kFactorFirst) readonly buffer First { uint first[]; };
layout(std430, binding = kFactorOut) buffer Factor { float factor[]; };              // shooters x receivers
layout(std430, binding = kFactorPartialsOut) writeonly buffer Landing { float rowLanding[]; };
layout(std430, binding = kFactorThrough) readonly buffer Through { uint through[]; };  // shooters x receivers
layout(std430, binding = kFactorChannelThrough) readonly buffer ChannelThrough { uint channelThrough[]; };  // 3 planes
layout(std430, binding = kFactorState) readonly buffer State { ShotState state; };  // kFactorShotRow only
layout(push_constant) uniform Push { FactorBatchPush pc; };

#define LUZ_SHOT_SCALE_OF_ONLY
#include "shared/receiver_factor.h"
#include "shared/shot_scale.h"

shared vec2 sums[kDistributeWorkgroupSize];

// The workgroup's sum of its invocations' values (a fixed-shape tree: deterministic).
vec2 workgroupSum(vec2 value) {
    uint lane = gl_LocalInvocationID.x;
    barrier();  // the previous sum's reads of sums[0] are done
    sums[lane] = value;
    barrier();
    for (uint stride = kDistributeWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) sums[lane] += sums[lane + stride];
        barrier();
    }
    return sums[0];
}

void main() {
    bool shotRow = (pc.flags & kFactorShotRow) != 0u;
    uint s = shotRow ? state.shooter : pc.firstShooter + gl_WorkGroupID.x, lane = gl_LocalInvocationID.x;
    if (s >= pc.shooters) return;  // the whole workgroup (shotRow: the shooting has stopped)
    bool elements = (pc.flags & kFactorElements) != 0u;
    bool specularParts = (pc.flags & kFactorThroughSpecular) != 0u;
    bool channels = (pc.flags & kFactorThroughChannels) != 0u;  // factor[] then has three planes
    uint skipFirst = elements ? first[s] : s, skipEnd = elements ? first[s + 1u] : s + 1u;
    uint base = shotRow ? 0u : s * pc.receivers;
    PatchGpu shooter = shooters[s];
    float area = shooter.centreArea.w;
    bool finish = (pc.flags & kFactorFinish) != 0u;
    float after = 0.0;
    if (!finish) {
        // Each invocation makes, scales and caps its own receivers j = lane (mod size): only the
        // row's sums cross invocations (shared memory).
        vec2 sum = vec2(0.0);
        for (uint j = lane; j < pc.receivers; j += kDistributeWorkgroupSize) {
            float value = 0.0;
            if (j < skipFirst || j >= skipEnd) {
                // With mirrors and glass, the closed forms take the row's direct part only (the
                // device adds every specular deposit to the row and to `through` alike, so the
                // difference is exact).
                uint direct = row[base + j];
                if (specularParts) direct -= through[base + j];
                float f = float(direct) * pc.rowUnit;
                value = cappedReceiverFactor(shooter, receivers[j], f, float(coverage[base + j]) * pc.rowUnit);
                sum += vec2(receivers[j].centreArea.w * value, f);
            }
            factor[base + j] = value;
        }
        float landing;
        float scale = shotScaleOf(workgroupSum(sum), area, false, landing);
        for (uint j = lane; j < pc.receivers; j += kDistributeWorkgroupSize) {
            float value = factor[base + j];
            if (value <= 0.0) continue;
            float a = receivers[j].centreArea.w;
            value = min(value * scale, min(1.0, area / a));
            factor[base + j] = value;
            after += a * value;
        }
        // The column bound comes next (shot_balance.comp), then kFactorFinish adds the rest.
        if ((pc.flags & kFactorDirectOnly) != 0u) return;
    } else {
        // The direct part as the column bound left it.
        for (uint j = lane; j < pc.receivers; j += kDistributeWorkgroupSize)
            after += receivers[j].centreArea.w * max(factor[base + j], 0.0);
    }
    // What came through mirrors and glass, by reciprocity after the scale (radiosity/solve/
    // shooting.cpp, addSpecularShot: F_ji += F_ij^s A_i / A_j, at most min(1, A_i / A_j); the
    // shooter's own image too).
    // Tinting mirrors and glass: each channel's plane gets the direct part and its own specular
    // part, and the landing fraction is the channels' mean (ambient.cpp, landingFraction).
    uint plane = shotRow ? pc.receivers : pc.shooters * pc.receivers;
    if (specularParts && area > 0.0)
        for (uint j = lane; j < pc.receivers; j += kDistributeWorkgroupSize) {
            float a = receivers[j].centreArea.w;
            float value = max(factor[base + j], 0.0);
            if (!channels) {
                float t = float(through[base + j]) * pc.rowUnit;
                if (!(t > 0.0) || !(a > 0.0)) continue;
                float added = min(value + t * area / a, pc.specularCap * min(1.0, area / a));
                after += a * (added - value);
                factor[base + j] = added;
                continue;
            }
            float gained = 0.0;
            for (uint c = 0u; c < 3u; ++c) {
                float t = float(channelThrough[c * plane + base + j]) * pc.rowUnit;
                float added = t > 0.0 && a > 0.0 ? min(value + t * area / a, pc.specularCap * min(1.0, area / a)) : value;
                gained += a * (added - value);
                factor[c * plane + base + j] = added;
            }
            after += gained / 3.0;
        }
    float delivered = workgroupSum(vec2(after, 0.0)).x;
    // Capped at the rows' bound, as the CPU's (ambient.h, landingFraction): 1 but where surfaces
    // both mirror and diffuse land the same light again.
    if (lane == 0u) rowLanding[s] = area > 0.0 ? clamp(delivered / area, 0.0, pc.specularCap) : 0.0;
}
