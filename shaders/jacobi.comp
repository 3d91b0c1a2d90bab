#version 450
// One Jacobi sweep on the GPU: B_out = E + rho * (F B_in) for the rows of this dispatch (per
// channel with F_c where mirrors or glass tint: pc.channels 3), and the
// sweep's residual max |B_out - B_in| reduced with atomicMax on float bits (non-negative floats
// order like their bit patterns). LUZ_F64 accumulates and stores B in double precision.
// LUZ_FIXED_F: F is the hemicube reduction's fixed point (uint, 2^-31 units), left on the device
// where the hemicubes made it (HemicubeGpu::formFactorMatrixOnDevice); each entry becomes the
// float the host's copy holds (float(uint) then an exact power-of-two scale). LUZ_FIXED_F64: both.
#extension GL_GOOGLE_include_directive : require
#include "shared/solver_gpu.h"

#ifdef LUZ_FIXED_F64
#define LUZ_F64
#define LUZ_FIXED_F
#endif

#ifdef LUZ_F64
#define REAL double
#define REAL3 dvec3
#define REAL4 dvec4
#else
#define REAL float
#define REAL3 vec3
#define REAL4 vec4
#endif

layout(local_size_x = kJacobiWorkgroupSize) in;
#ifdef LUZ_FIXED_F
layout(std430, binding = kJacobiBindingF) readonly buffer FormFactors { uint fixedF[]; };
#define ENTRY(k) (float(fixedF[k]) * 4.656612873077393e-10)  // 2^-31
#else
layout(std430, binding = kJacobiBindingF) readonly buffer FormFactors { float F[]; };
#define ENTRY(k) F[k]
#endif
layout(std430, binding = kJacobiBindingEmission) readonly buffer Emission { vec4 E[]; };
layout(std430, binding = kJacobiBindingRho) readonly buffer Reflectance { vec4 rho[]; };
layout(std430, binding = kJacobiBindingIn) readonly buffer In { REAL4 Bin[]; };
layout(std430, binding = kJacobiBindingOut) writeonly buffer Out { REAL4 Bout[]; };
layout(std430, binding = kJacobiBindingResidual) buffer Residual { uint residualBits[2]; };
layout(push_constant) uniform Push { JacobiPush pc; };

shared REAL3 partial[kJacobiWorkgroupSize];

void main() {
    uint row = pc.rowOffset + gl_WorkGroupID.x;
    uint lane = gl_LocalInvocationID.x;
    REAL3 sum = REAL3(0);
    if (row < pc.n) {
        uint base = row * pc.n;
        if (pc.channels == 3u) {  // channel c's row in block c (FormFactorMatrix's layout)
            uint plane = pc.n * pc.n;
            for (uint j = lane; j < pc.n; j += kJacobiWorkgroupSize)
                sum += REAL3(ENTRY(base + j), ENTRY(plane + base + j), ENTRY(2u * plane + base + j)) * Bin[j].xyz;
        } else {
            for (uint j = lane; j < pc.n; j += kJacobiWorkgroupSize) sum += REAL(ENTRY(base + j)) * Bin[j].xyz;
        }
    }
    partial[lane] = sum;
    barrier();
    // Fixed-shape tree reduction: the same order every run, so results are deterministic.
    for (uint stride = kJacobiWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) partial[lane] += partial[lane + stride];
        barrier();
    }
    if (lane == 0u && row < pc.n) {
        REAL3 b = REAL3(E[row].xyz) + REAL3(rho[row].xyz) * partial[0];
        Bout[row] = REAL4(b, 0);
        REAL3 change = abs(b - Bin[row].xyz);
        float c = float(max(change.x, max(change.y, change.z)));
        REAL3 old = Bin[row].xyz;
        float m = float(max(old.x, max(old.y, old.z)));
        atomicMax(residualBits[0], floatBitsToUint(c));
        atomicMax(residualBits[1], floatBitsToUint(max(m, 0.0)));
    }
}
