#version 450
// Progressive refinement over patches and elements, after the shot: what patch p's elements
// received is unshot radiosity of p in proportion to area, dB_p += sum_{e in p} dB_e A_e / A_p
// (Cohen, Greenberg, Immel & Brock 1986), so p's radiosity stays its elements' area mean. One
// invocation per patch over its consecutive elements: no float atomics, a fixed summation order.
// The shooter also adds its shot to what it has sent (the split's re-gathering weighs by it).
#extension GL_GOOGLE_include_directive : require
#include "shared/progressive_gpu.h"

#ifdef LUZ_F64
#define REAL double
#define REAL3 dvec3
#define REAL4 dvec4
#else
#define REAL float
#define REAL3 vec3
#define REAL4 vec4
#endif

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = kElementShootState) readonly buffer State { ShotState state; };
layout(std430, binding = kElementShootDelta) readonly buffer Delta { REAL4 delta[]; };
layout(std430, binding = kElementShootFirst) readonly buffer First { uint first[]; };
layout(std430, binding = kElementShootWeight) readonly buffer Weight { float weight[]; };
layout(std430, binding = kElementShootUnshot) buffer Unshot { REAL4 unshot[]; };
layout(std430, binding = kElementShootSent) buffer Sent { REAL4 sent[]; };
layout(push_constant) uniform Push { ElementShootPush pc; };

void main() {
    uint p = gl_GlobalInvocationID.x;
    if (p >= pc.patches || state.shooter >= pc.patches) return;
    REAL3 sum = REAL3(0);
    for (uint e = first[p]; e < first[p + 1u]; ++e) sum += delta[e].xyz * REAL(weight[e]);
    unshot[p].xyz += sum;
    if (p == state.shooter) sent[p].xyz += REAL3(state.shot.xyz);
}
