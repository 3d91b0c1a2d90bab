#version 450
// No receiver gathers more than its hemisphere (radiosity/solve/shooting/shot_balance.h; the CPU's
// balanceShots, pass for pass): over every shooter's batched factors, columns above 1 are scaled
// to 1 and each row gives what that took back to the receivers still below 1, in proportion to
// what they take, each F_js at most min(1, A_s / A_j). The host records kBalanceMaxPasses passes
// (columns, then rows) into bounded submissions; the stop test is on the device: the first pass
// with no column above 1 sets kBalanceStopped and every later dispatch returns at once. The last
// pass only scales. Sums in float (the CPU's in double).
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = kBalanceReceivers) readonly buffer Receivers { PatchGpu receivers[]; };
layout(std430, binding = kBalanceFactors) buffer Factors { float factor[]; };
layout(std430, binding = kBalanceColumns) buffer Columns { float column[]; };
layout(std430, binding = kBalanceTargets) buffer Targets { float target[]; };
layout(std430, binding = kBalanceState) coherent buffer State { uint state[]; };
layout(push_constant) uniform Push { BalancePush pc; };

// shot_balance.cpp's kFull and kAbove.
const float kFull = 1.0 - 1e-4;
const float kAbove = 1.0 + 1e-6;

shared vec2 sums[kDistributeWorkgroupSize];

vec2 workgroupSum(vec2 value) {
    uint lane = gl_LocalInvocationID.x;
    barrier();
    sums[lane] = value;
    barrier();
    for (uint stride = kDistributeWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) sums[lane] += sums[lane + stride];
        barrier();
    }
    return sums[0];
}

void main() {
    uint lane = gl_LocalInvocationID.x;
    if (pc.mode == kBalanceModeColumns) {
        uint j = gl_GlobalInvocationID.x;
        if (j >= pc.n || state[kBalanceStopped] != 0u) return;
        float sum = 0.0;
        for (uint s = 0u; s < pc.n; ++s) sum += factor[s * pc.n + j];
        column[j] = sum;
        if (sum > kAbove) atomicOr(state[kBalancePassAbove + pc.pass], 1u);
        if (pc.pass == 0u) {
            if (sum > 1.0) atomicAdd(state[kBalanceAbove], 1u);
            atomicMax(state[kBalanceLargest], floatBitsToUint(sum));  // non-negative floats order as uints
        }
        return;
    }
    uint s = gl_WorkGroupID.x;
    if (s >= pc.n) return;
    uint base = s * pc.n;
    if (pc.mode == kBalanceModeTargets) {
        vec2 sum = vec2(0.0);
        for (uint j = lane; j < pc.n; j += kDistributeWorkgroupSize) sum.x += receivers[j].centreArea.w * factor[base + j];
        sum = workgroupSum(sum);
        if (lane == 0u) target[s] = sum.x;
        return;
    }
    // kBalanceModeRows. Uniform over the workgroup: every invocation reads the same words.
    if (state[kBalanceStopped] != 0u) return;
    if (state[kBalancePassAbove + pc.pass] == 0u) {
        if (lane == 0u) state[kBalanceStopped] = 1u;
        return;
    }
    if (s == 0u && lane == 0u) atomicMax(state[kBalancePasses], pc.pass + 1u);
    vec2 sum = vec2(0.0);  // x: to full receivers, y: to the others
    for (uint j = lane; j < pc.n; j += kDistributeWorkgroupSize) {
        float value = factor[base + j];
        if (value == 0.0) continue;
        float c = column[j];
        if (c > 1.0) value *= 1.0 / c;
        factor[base + j] = value;
        float a = receivers[j].centreArea.w * value;
        if (c >= kFull) sum.x += a;
        else sum.y += a;
    }
    sum = workgroupSum(sum);
    float t = target[s];
    if (pc.pass + 1u == kBalanceMaxPasses || !(sum.y > 0.0) || !(t > sum.x + sum.y)) return;
    float k = (t - sum.x) / sum.y;
    float area = receivers[s].centreArea.w;
    for (uint j = lane; j < pc.n; j += kDistributeWorkgroupSize) {
        float value = factor[base + j];
        if (value == 0.0 || column[j] >= kFull) continue;
        factor[base + j] = min(value * k, min(1.0, area / receivers[j].centreArea.w));
    }
}
