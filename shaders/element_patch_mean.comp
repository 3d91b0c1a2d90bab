#version 450
// Patch radiosity as the area-weighted mean of its elements' (patches and elements, Cohen,
// Greenberg, Immel & Brock 1986): B_p = sum_{e in p} (A_e / A_p) B_e, elements in order.
#extension GL_GOOGLE_include_directive : require
#include "shared/element_jacobi_gpu.h"

#ifdef LUZ_F64
#define REAL double
#define REAL4 dvec4
#else
#define REAL float
#define REAL4 vec4
#endif

layout(local_size_x = kPatchMeanWorkgroupSize) in;
layout(std430, binding = kPatchMeanBindingElements) readonly buffer Elements { REAL4 Be[]; };
layout(std430, binding = kPatchMeanBindingWeight) readonly buffer Weights { REAL weight[]; };
layout(std430, binding = kPatchMeanBindingFirst) readonly buffer First { uint first[]; };
layout(std430, binding = kPatchMeanBindingPatch) writeonly buffer Patches { REAL4 Bp[]; };
layout(push_constant) uniform Push { ElementJacobiPush pc; };

void main() {
    uint p = gl_GlobalInvocationID.x;
    if (p >= pc.patches) return;
    REAL4 sum = REAL4(0);
    for (uint e = first[p]; e < first[p + 1u]; ++e) sum += weight[e] * Be[e];
    Bp[p] = sum;
}
