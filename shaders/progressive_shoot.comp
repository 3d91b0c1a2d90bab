#version 450
// Progressive refinement (Cohen, Chen, Wallace & Greenberg 1988), many shots in one dispatch of
// one workgroup, every shooter's receiver factors already made (progressive_factors.comp). Each
// shot: the patch with the most unshot power is chosen (ties to the lowest index, as
// progressive_select.comp), its unshot radiosity taken, and every receiver j gathers
// dB_j = rho_j F_ji dB_i; the stop test (unshot power below the tolerance, the shot limit, nothing
// left) is made on the device before every shot, so the shots do not depend on how many a
// dispatch holds. Invocation `lane` owns receivers j = lane (mod size) in every shot, and the
// choice for the next shot is made while distributing this one, so a shot is one pass over the
// patches and a shared-memory reduction: no pass, barrier or host round trip per shot.
// LUZ_F64: B and the unshot radiosity in double precision.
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

layout(local_size_x = kShootLoopWorkgroupSize) in;
layout(std430, binding = kLoopBindingPatches) readonly buffer Patches { PatchGpu patches[]; };
layout(std430, binding = kLoopBindingRho) readonly buffer Reflectance { vec4 rho[]; };
layout(std430, binding = kLoopBindingB) buffer Radiosity { REAL4 B[]; };
layout(std430, binding = kLoopBindingUnshot) buffer Unshot { REAL4 unshot[]; };
layout(std430, binding = kLoopBindingState) buffer State { ShotState state; };
layout(std430, binding = kLoopBindingFactors) readonly buffer Factors { float factors[]; };
layout(std430, binding = kLoopBindingRowLanding) readonly buffer RowLanding { float rowLanding[]; };
layout(std430, binding = kLoopBindingLanding) buffer Landing { float landing[]; };
layout(std430, binding = kLoopBindingCompensation) buffer Compensation { vec4 compensation[]; };
layout(push_constant) uniform Push { ShootLoopPush pc; };

shared float bestPower[kShootLoopWorkgroupSize];
shared uint bestIndex[kShootLoopWorkgroupSize];
shared REAL totalPower[kShootLoopWorkgroupSize];
shared uint chosen;
shared REAL4 shot;

// This invocation's share of the choice: its receivers' largest unshot power and their total.
float best;
uint index;
REAL total;

void count(uint i, REAL4 u) {
    // By magnitude, as progressive_select.comp (it says why).
    REAL exact = (abs(u.x) + abs(u.y) + abs(u.z)) * REAL(patches[i].centreArea.w);
    float power = float(exact);
    total += exact;
    if (power > best) { best = power; index = i; }
}

void main() {
    uint lane = gl_LocalInvocationID.x;
    best = -1.0;
    index = 0xFFFFFFFFu;
    total = REAL(0);
    for (uint i = lane; i < pc.n; i += kShootLoopWorkgroupSize) count(i, unshot[i]);
    for (uint k = 0u; k < pc.shots; ++k) {
        bestPower[lane] = best;
        bestIndex[lane] = index;
        totalPower[lane] = total;
        barrier();
        for (uint stride = kShootLoopWorkgroupSize / 2u; stride > 0u; stride /= 2u) {
            if (lane < stride) {
                float p = bestPower[lane + stride];
                uint q = bestIndex[lane + stride];
                if (p > bestPower[lane] || (p == bestPower[lane] && q < bestIndex[lane])) {
                    bestPower[lane] = p;
                    bestIndex[lane] = q;
                }
                totalPower[lane] += totalPower[lane + stride];
            }
            barrier();
        }
        if (lane == 0u) {
            uint s = bestIndex[0];
            state.unshotPower = float(totalPower[0]);
            bool stop = s >= pc.n || float(totalPower[0]) < pc.stopPower || state.shots >= pc.maxShots ||
                        !(bestPower[0] > 0.0);
            chosen = stop ? pc.n : s;
            state.shooter = chosen;
            if (!stop) state.shots += 1u;
        }
        barrier();
        uint s = chosen;
        if (s >= pc.n) break;  // the same for every invocation (shared)
        if (s % kShootLoopWorkgroupSize == lane) {  // its owner takes the shot
            shot = unshot[s];
            unshot[s] = REAL4(0);
            landing[s] = rowLanding[s];
            state.shot = vec4(shot);
        }
        barrier();
        REAL3 dBi = shot.xyz;
        uint base = s * pc.n;
        best = -1.0;
        index = 0xFFFFFFFFu;
        total = REAL(0);
        for (uint j = lane; j < pc.n; j += kShootLoopWorkgroupSize) {
            REAL4 u = unshot[j];
            // j == s too: a shooter that sees itself in a mirror gets its image back as unshot
            // (its factor is 0 otherwise; progressive_stepper.cpp does the same).
            // Tinting mirrors and glass: a factor per channel, in three planes of n x n.
            uint plane = pc.n * pc.n;
            vec3 factor = pc.channels == 3u
                              ? vec3(factors[base + j], factors[plane + base + j], factors[2u * plane + base + j])
                              : vec3(factors[base + j]);
            if (factor.x > 0.0 || factor.y > 0.0 || factor.z > 0.0) {
                REAL3 dB = REAL3(rho[j].xyz) * dBi * REAL3(factor);
#ifdef LUZ_F64
                B[j].xyz += dB;
#else
                // Neumaier's compensated sum, as progressive_distribute.comp keeps B (it says why).
                precise vec3 sum = B[j].xyz;
                precise vec3 sumAfter = sum + dB;
                precise vec3 big = mix(dB, sum, greaterThanEqual(abs(sum), abs(dB)));
                precise vec3 small = mix(sum, dB, greaterThanEqual(abs(sum), abs(dB)));
                precise vec3 lost = (big - sumAfter) + small;
                B[j].xyz = sumAfter;
                compensation[j].xyz += lost;
#endif
                u.xyz += dB;
                unshot[j] = u;
            }
            count(j, u);
        }
    }
}
