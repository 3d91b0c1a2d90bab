// GLSL only: the scale that makes a shot conserve energy, from progressive_factor.comp's
// per-workgroup sums (radiosity/solve/shooting/shooting.h, conserveShot: the row is scaled so sum_j A_j F_ji is
// A_i times what the shooter's hemicube sees). The includer declares
// `vec2 partials[]` (or defines LUZ_SHOT_SCALE_OF_ONLY for shotScaleOf alone). Every invocation of
// the workgroup must call shotScale (it has barriers).
#ifndef LUZ_SHARED_SHOT_SCALE_H
#define LUZ_SHARED_SHOT_SCALE_H

// The scale from a row's sums (x: sum_j A_j F_ji, y: sum_j F_ij of the hemicube), for one shot
// (shotScale) or once per shooter (progressive_factors.comp). landing: as shotScale's.
float shotScaleOf(vec2 total, float shooterArea, bool receiverFactors, out float landing) {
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

#ifndef LUZ_SHOT_SCALE_OF_ONLY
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
    return shotScaleOf(shotSums[0], shooterArea, receiverFactors, landing);
}
#endif

#endif
