// GLSL only: the scale that makes a shot conserve energy, from progressive_factor.comp's
// per-workgroup sums (radiosity/shooting.h, conserveShot: the row is scaled so sum_j A_j F_ji is
// A_i times what the shooter's hemicube sees). The includer declares
// `vec2 partials[]`. Every invocation of the workgroup must call it (it has barriers).
#ifndef LUZ_SHARED_SHOT_SCALE_H
#define LUZ_SHARED_SHOT_SCALE_H

shared vec2 shotSums[kDistributeWorkgroupSize];

// groups: how many partials; receiverFactors: the row held F_ji already (a matrix column, taken as
// it is, as the CPU takes it). landing: the shot's landing fraction after the scale (ambient.h),
// -1 (unknown) for a matrix column.
float shotScale(uint groups, float shooterArea, bool receiverFactors, out float landing) {
    uint lane = gl_LocalInvocationID.x;
    vec2 sum = vec2(0.0);
    for (uint k = lane; k < groups; k += kDistributeWorkgroupSize) sum += partials[k];
    shotSums[lane] = sum;
    barrier();
    for (uint stride = kDistributeWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) shotSums[lane] += shotSums[lane + stride];
        barrier();
    }
    vec2 total = shotSums[0];
    float delivered = shooterArea > 0.0 ? total.x / shooterArea : 0.0;
    float seen = min(total.y, 1.0);
    // A matrix column's landing fraction is its sum against reciprocity, which a hemicube matrix
    // keeps only to a few percent, and near rho = 1 the ambient term is 1 / (1 - rho) times as
    // sensitive to it: unknown (ambient.h then takes the closed-room estimate).
    if (receiverFactors) {
        landing = -1.0;
        return 1.0;
    }
    if (!(delivered > 0.0)) {
        landing = 0.0;
        return 1.0;
    }
    // Both ways, as the CPU (shooting.cpp says why); the distribution caps each F_ji at
    // min(1, A_i / A_j) after it, which this landing fraction leaves out (it binds only on
    // degenerate rows).
    landing = seen;
    return seen / delivered;
}

#endif
