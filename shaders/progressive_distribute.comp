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

// Differential area at p (normal n) to polygon s, clipped to the half-space in front.
float pointToPolygon(vec3 p, vec3 n, PolygonGpu s) {
    vec3 clipped[8];
    uint count = 0u;
    uint m = uint(s.corners[0].w);
    for (uint k = 0u; k < m; ++k) {
        vec3 a = s.corners[k].xyz - p;
        vec3 b = s.corners[(k + 1u) % m].xyz - p;
        float da = dot(a, n), db = dot(b, n);
        if (da > 0.0) clipped[count++] = a;
        if ((da > 0.0) != (db > 0.0)) clipped[count++] = a + (b - a) * (da / (da - db));
    }
    if (count < 3u) return 0.0;
    float sum = 0.0;
    for (uint k = 0u; k < count; ++k) {
        vec3 a = clipped[k], b = clipped[(k + 1u) % count];
        vec3 c = cross(a, b);
        float cl = length(c);
        if (cl > 0.0) sum += atan(cl, dot(a, b)) * dot(n, c) / cl;
    }
    return abs(sum) / (2.0 * 3.14159265358979);
}

// The same to every polygon of a patch (a group's polygons do not overlap: their factors add).
float pointToPatch(vec3 p, vec3 n, PatchGpu s) {
    float sum = 0.0;
    for (uint k = 0u; k < s.polygons.y; ++k) sum += pointToPolygon(p, n, polygons[s.polygons.x + k]);
    return sum;
}

void main() {
    uint j = gl_GlobalInvocationID.x;
    uint s = state.shooter;
    if (j >= pc.n || j == s || s >= pc.n) return;
    float f = float(row[j]) * kRowFixedScale;
    float receiverFactor = 0.0;
    if (pc.rowIsReceiverFactor != 0u) {
        receiverFactor = f;
    } else {
        PatchGpu shooter = patches[s];
        PatchGpu receiver = patches[j];
        float covered = float(coverage[j]) * kRowFixedScale;
        float visibility;
        if (covered > 0.0) {
            visibility = min(1.0, f / covered);
        } else {
            // No cell centre on j at this resolution: visible if in front of the shooter at all:
            // any corner of j in front of the shooter's plane (shooting.cpp says why), and its
            // centre too (a piece cut off above a ceiling only touches the ceiling's plane).
            visibility = 0.0;
            for (uint k = 0u; k < receiver.polygons.y; ++k) {
                PolygonGpu polygon = polygons[receiver.polygons.x + k];
                for (uint c = 0u; c < uint(polygon.corners[0].w); ++c)
                    if (dot(polygon.corners[c].xyz - shooter.centreArea.xyz, shooter.normal.xyz) > 0.0) visibility = 1.0;
            }
            if (!(dot(shooter.normal.xyz, receiver.centreArea.xyz - shooter.centreArea.xyz) > 0.0)) visibility = 0.0;
        }
        if (visibility > 0.0) {
            // The closed form from the receiver's centre unless it is much larger than the
            // shooter, then from the shooter's, by reciprocity (radiosity/shooting.cpp says why).
            // Only where the shooter is a point at that distance, and j faces it (the shooter-centred
            // form clips to the shooter's half-space only).
            vec3 d = receiver.centreArea.xyz - shooter.centreArea.xyz;
            bool shooterIsAPoint =
                shooter.centreArea.w * kShooterPointDistanceRatio * kShooterPointDistanceRatio < dot(d, d);
            bool facesShooter = dot(receiver.normal.xyz, -d) > 0.0;
            float reverse = !(receiver.centreArea.w > kReceiverCentredAreaRatio * shooter.centreArea.w && shooterIsAPoint)
                                ? pointToPatch(receiver.centreArea.xyz, receiver.normal.xyz, shooter)
                            : facesShooter ? pointToPatch(shooter.centreArea.xyz, shooter.normal.xyz, receiver) *
                                                 (shooter.centreArea.w / receiver.centreArea.w)
                                           : 0.0;
            receiverFactor = reverse > 0.0 ? reverse * visibility : f * shooter.centreArea.w / receiver.centreArea.w;
        }
    }
    if (receiverFactor <= 0.0) return;
    REAL3 dB = REAL3(rho[j].xyz) * REAL3(state.shot.xyz) * REAL(receiverFactor);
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
