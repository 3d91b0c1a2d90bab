#version 450
// Progressive refinement over patches and elements, the shot (Cohen, Greenberg, Immel & Brock
// 1986): every element e not of the shooting patch i gathers dB_e = rho_e F_e,i dB_i, F_e,i from
// progressive_factor.comp (the closed form from e's centre to i's polygons times the visibility
// i's hemicube over the elements measured, as radiosity/solve/shooting/shooting.cpp does on the CPU) scaled so
// the shot sends no more than the hemicube sees (shared/shot_scale.h). dB_e goes into e's received
// light and into delta[e], which progressive_element_gather.comp adds to the patches' unshot
// radiosity. LUZ_F64: received light and deltas in double precision. With kElementShootFactorRows
// (mirrors and glass: extended form factors) the factors come whole from progressive_factors.comp,
// per channel where the surfaces tint, and with them the shooter's landing fraction.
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
layout(std430, binding = kElementShootPatches) readonly buffer Patches { PatchGpu patches[]; };
layout(std430, binding = kElementShootElements) readonly buffer Elements { PatchGpu elements[]; };
layout(std430, binding = kElementShootRho) readonly buffer Reflectance { vec4 rho[]; };
layout(std430, binding = kElementShootReceived) buffer Received { REAL4 received[]; };
layout(std430, binding = kElementShootCompensation) buffer Compensation { vec4 compensation[]; };
layout(std430, binding = kElementShootState) readonly buffer State { ShotState state; };
layout(std430, binding = kElementShootFactor) readonly buffer Factor { float factors[]; };
layout(std430, binding = kElementShootPartials) readonly buffer Partials { vec2 partials[]; };
layout(std430, binding = kElementShootLanding) buffer Landing { float landing[]; };
layout(std430, binding = kElementShootDelta) writeonly buffer Delta { REAL4 delta[]; };
layout(std430, binding = kElementShootFirst) readonly buffer First { uint first[]; };
layout(std430, binding = kElementShootRowLanding) readonly buffer RowLanding { float rowLanding[]; };
layout(push_constant) uniform Push { ElementShootPush pc; };

#include "shared/shot_scale.h"

// The shot's factor of element j, per channel: made whole before the shot (kElementShootFactorRows;
// the shooter's own elements may see themselves in a mirror), or scaled here so the shot sends no
// more than the hemicube sees.
vec3 shotFactor(uint j, uint s, float scale) {
    if ((pc.flags & kElementShootFactorRows) != 0u) {
        uint base = pc.rowStride * s, plane = pc.rowStride != 0u ? pc.patches * pc.elements : pc.elements;
        if ((pc.flags & kElementShootChannels) == 0u) return vec3(factors[base + j]);
        return vec3(factors[base + j], factors[plane + base + j], factors[2u * plane + base + j]);
    }
    if (j >= first[s] && j < first[s + 1u]) return vec3(0.0);  // its own element
    return vec3(min(factors[j] * scale, min(1.0, patches[s].centreArea.w / elements[j].centreArea.w)));
}

void main() {
    uint j = gl_GlobalInvocationID.x;
    uint s = state.shooter;
    float shotLanding = 0.0, scale = 1.0;
    if ((pc.flags & kElementShootFactorRows) != 0u) shotLanding = s < pc.patches ? rowLanding[s] : 0.0;
    else scale = shotScale((pc.elements + kDistributeWorkgroupSize - 1u) / kDistributeWorkgroupSize,
                           s < pc.patches ? patches[s].centreArea.w : 0.0, false, shotLanding);
    if (j == 0u && s < pc.patches) landing[s] = shotLanding;
    if (j >= pc.elements) return;
    delta[j] = REAL4(0);
    if (s >= pc.patches) return;  // stopped
    vec3 factor = shotFactor(j, s, scale);
    if (!any(greaterThan(factor, vec3(0.0)))) return;
    REAL3 dB = REAL3(rho[j].xyz) * REAL3(state.shot.xyz) * REAL3(factor);
    delta[j] = REAL4(dB, 0);
#ifdef LUZ_F64
    received[j].xyz += dB;
#else
    // Neumaier's compensated sum, as progressive_distribute.comp keeps B (it says why).
    precise vec3 sum = received[j].xyz;
    precise vec3 total = sum + dB;
    precise vec3 big = mix(dB, sum, greaterThanEqual(abs(sum), abs(dB)));
    precise vec3 small = mix(sum, dB, greaterThanEqual(abs(sum), abs(dB)));
    precise vec3 lost = (big - total) + small;
    received[j].xyz = total;
    compensation[j].xyz += lost;
#endif
}
