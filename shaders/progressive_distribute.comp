#version 450
// Progressive refinement, step 3: every receiver j gathers dB_j = rho_j F_ji dB_shooter. F_ji is
// the closed-form factor from j's centre to the shooter's polygons (Lambert's formula) times the
// visibility the shooter's hemicube measured (cells j won over cells j covered), after Baum,
// Rushmeier, Winget 1989, as radiosity/shooting.cpp does on the CPU. LUZ_F64: B and the unshot
// radiosity accumulate in double precision.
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
layout(std430, binding = kShootBindingRow) readonly buffer Row { uint row[]; };
layout(std430, binding = kShootBindingCoverage) readonly buffer Coverage { uint coverage[]; };
layout(std430, binding = kShootBindingPolygons) readonly buffer Polygons { PolygonGpu polygons[]; };
layout(std430, binding = kShootBindingCompensation) buffer Compensation { vec4 compensation[]; };
layout(push_constant) uniform Push { ShootPush pc; };

#include "shared/receiver_factor.h"

void main() {
    uint j = gl_GlobalInvocationID.x;
    uint s = state.shooter;
    if (j >= pc.n || j == s || s >= pc.n) return;
    float f = float(row[j]) * kRowFixedScale;
    // A matrix column holds F_ji already; a hemicube row is turned into it (shared/receiver_factor.h).
    float factor = pc.rowIsReceiverFactor != 0u ? f : receiverFactor(patches[s], patches[j], f, float(coverage[j]) * kRowFixedScale);
    if (factor <= 0.0) return;
    REAL3 dB = REAL3(rho[j].xyz) * REAL3(state.shot.xyz) * REAL(factor);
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
