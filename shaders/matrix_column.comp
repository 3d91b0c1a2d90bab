#version 450
// Test and benchmark row source for GPU progressive refinement: writes column `shooter` of a
// stored gathering matrix (F_ji for every j) as fixed point, so the GPU shooting solves exactly
// the system the matrix solvers do.
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = 0) readonly buffer FormFactors { float F[]; };
layout(std430, binding = 1) readonly buffer State { ShotState state; };
layout(std430, binding = 2) writeonly buffer Row { uint row[]; };
layout(push_constant) uniform Push { ShootPush pc; };

void main() {
    uint j = gl_GlobalInvocationID.x;
    if (j >= pc.n) return;
    uint s = state.shooter;
    row[j] = s < pc.n ? uint(clamp(F[j * pc.n + s], 0.0, 1.0) * 2147483648.0 + 0.5) : 0u;
}
