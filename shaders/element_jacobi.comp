#version 450
// One element Jacobi sweep (radiosity/elements/element_gathering.h): B_out[e] = E_e + rho_e sum_p F_e,p B_p
// for the element rows of this dispatch (per channel where F has three), B_p the area means of B_in (element_patch_mean.comp), and
// the sweep's residual max |B_out - B_in| reduced with atomicMax on float bits (non-negative floats
// order like their bit patterns), as jacobi.comp does for patches. LUZ_F64: double accumulation.
#extension GL_GOOGLE_include_directive : require
#include "shared/element_jacobi_gpu.h"

#ifdef LUZ_F64
#define REAL double
#define REAL3 dvec3
#define REAL4 dvec4
#else
#define REAL float
#define REAL3 vec3
#define REAL4 vec4
#endif

layout(local_size_x = kElementJacobiWorkgroupSize) in;
layout(std430, binding = kElementJacobiBindingF) readonly buffer FormFactors { float F[]; };
layout(std430, binding = kElementJacobiBindingEmission) readonly buffer Emission { vec4 E[]; };
layout(std430, binding = kElementJacobiBindingRho) readonly buffer Reflectance { vec4 rho[]; };
layout(std430, binding = kElementJacobiBindingIn) readonly buffer In { REAL4 Bin[]; };
layout(std430, binding = kElementJacobiBindingOut) writeonly buffer Out { REAL4 Bout[]; };
layout(std430, binding = kElementJacobiBindingPatch) readonly buffer Patches { REAL4 Bp[]; };
layout(std430, binding = kElementJacobiBindingResidual) buffer Residual { uint residualBits[2]; };
layout(push_constant) uniform Push { ElementJacobiPush pc; };

shared REAL3 partial[kElementJacobiWorkgroupSize];

void main() {
    uint row = pc.rowOffset + gl_WorkGroupID.x;
    uint lane = gl_LocalInvocationID.x;
    REAL3 sum = REAL3(0);
    if (row < pc.elements) {
        uint base = row * pc.patches;
        if (pc.channels == 3u) {  // each channel its own block (tinting mirrors and glass)
            uint plane = pc.elements * pc.patches;
            for (uint p = lane; p < pc.patches; p += kElementJacobiWorkgroupSize)
                sum += REAL3(F[base + p], F[plane + base + p], F[2u * plane + base + p]) * Bp[p].xyz;
        } else {
            for (uint p = lane; p < pc.patches; p += kElementJacobiWorkgroupSize) sum += REAL(F[base + p]) * Bp[p].xyz;
        }
    }
    partial[lane] = sum;
    barrier();
    // Fixed-shape tree reduction: the same order every run, so results are deterministic.
    for (uint stride = kElementJacobiWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) partial[lane] += partial[lane + stride];
        barrier();
    }
    if (lane == 0u && row < pc.elements) {
        REAL3 b = REAL3(E[row].xyz) + REAL3(rho[row].xyz) * partial[0];
        Bout[row] = REAL4(b, 0);
        REAL3 old = Bin[row].xyz;
        REAL3 change = abs(b - old);
        float c = float(max(change.x, max(change.y, change.z)));
        float m = float(max(old.x, max(old.y, old.z)));
        atomicMax(residualBits[0], floatBitsToUint(c));
        atomicMax(residualBits[1], floatBitsToUint(max(m, 0.0)));
    }
}
