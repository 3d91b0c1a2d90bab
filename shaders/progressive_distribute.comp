#version 450
// Progressive refinement, step 3: every receiver j gathers dB_j = rho_j F_ji dB_shooter, F_ji from
// progressive_factor.comp (the closed form from j's centre times the hemicube's visibility, after
// Baum, Rushmeier, Winget 1989, as radiosity/solve/shooting/shooting.cpp does on the CPU) scaled so the shot sends
// no more than the shooter's hemicube sees (shared/shot_scale.h). LUZ_F64: B and the unshot
// radiosity accumulate in double precision. kShootWholeFactors (mirrors and glass): the factors
// come whole, per channel where they tint, and the shooter's own image in a mirror is not skipped.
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
layout(std430, binding = kShootBindingPatches) readonly buffer Patches { PatchGpu patches[]; };
layout(std430, binding = kShootBindingRho) readonly buffer Reflectance { vec4 rho[]; };
layout(std430, binding = kShootBindingB) buffer Radiosity { REAL4 B[]; };
layout(std430, binding = kShootBindingUnshot) buffer Unshot { REAL4 unshot[]; };
layout(std430, binding = kShootBindingState) readonly buffer State { ShotState state; };
layout(std430, binding = kShootBindingFactor) readonly buffer Factor { float factors[]; };
layout(std430, binding = kShootBindingPartials) readonly buffer Partials { vec2 partials[]; };
layout(std430, binding = kShootBindingLanding) buffer Landing { float landing[]; };
layout(std430, binding = kShootBindingCompensation) buffer Compensation { vec4 compensation[]; };
layout(std430, binding = kShootBindingRowLanding) readonly buffer RowLanding { float rowLanding[]; };
layout(push_constant) uniform Push { ShootPush pc; };

#include "shared/shot_scale.h"

void main() {
    uint j = gl_GlobalInvocationID.x;
    uint s = state.shooter;
    bool whole = (pc.flags & kShootWholeFactors) != 0u;
    float shotLanding = 0.0, scale = 1.0;
    if (whole) shotLanding = s < pc.n ? rowLanding[s] : 0.0;
    else scale = shotScale((pc.n + kDistributeWorkgroupSize - 1u) / kDistributeWorkgroupSize,
                           s < pc.n ? patches[s].centreArea.w : 0.0, (pc.flags & kShootRowIsReceiverFactor) != 0u,
                           shotLanding);
    if (j == 0u && s < pc.n) landing[s] = shotLanding;
    if (j >= pc.n || s >= pc.n) return;
    vec3 factor;
    if (!whole) {
        if (j == s) return;
        factor = vec3(min(factors[j] * scale, min(1.0, patches[s].centreArea.w / patches[j].centreArea.w)));
    } else if ((pc.flags & kShootChannels) != 0u) {
        factor = vec3(factors[j], factors[pc.n + j], factors[2u * pc.n + j]);
    } else {
        factor = vec3(factors[j]);
    }
    if (!any(greaterThan(factor, vec3(0.0)))) return;
    REAL3 dB = REAL3(rho[j].xyz) * REAL3(state.shot.xyz) * REAL3(factor);
#ifdef LUZ_F64
    B[j].xyz += dB;
#else
    // B is the sum of every shot a patch received, up to 50 per patch per patch; near rho = 1
    // the late ones are far below B's last float32 bit and plain addition dropped them (furnace
    // at rho 0.999, 248 000 shots: 5.0e-4 relative error in float, 1.4e-5 in double). Neumaier's
    // compensated sum (Neumaier 1974, an improved Kahan 1965) keeps the lost low part; the host
    // adds it to B at the end.
    precise vec3 sum = B[j].xyz;
    precise vec3 total = sum + dB;
    precise vec3 big = mix(dB, sum, greaterThanEqual(abs(sum), abs(dB)));
    precise vec3 small = mix(sum, dB, greaterThanEqual(abs(sum), abs(dB)));
    precise vec3 lost = (big - total) + small;
    B[j].xyz = total;
    compensation[j].xyz += lost;
#endif
    unshot[j].xyz += dB;
}
