#version 450
// Each row's sum of a form-factor matrix left on the device in fixed point (2^-31 units, as the
// hemicube reduction writes it): exact in 32 bits, since a hemicube's delta form factors add up
// to at most 2^31 (shared/hemicube_gpu.h). The solver's reflected-fraction bound and the sky's
// view of each patch need only these, so the matrix never goes to the host.
#extension GL_GOOGLE_include_directive : require
#include "shared/solver_gpu.h"

layout(local_size_x = kJacobiWorkgroupSize) in;
layout(std430, binding = 0) readonly buffer Matrix { uint F[]; };
layout(std430, binding = 1) writeonly buffer Sums { uint sums[]; };
layout(push_constant) uniform Push { JacobiPush pc; };

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= pc.n) return;
    uint sum = 0u;
    for (uint j = 0u; j < pc.n; ++j) sum += F[row * pc.n + j];
    sums[row] = sum;
}
