// Closest-hit ray casting through a binned-SAH BVH (Wald 2007) as raytrace/accel/bvh.cpp walks it:
// nearer child first by the sign of the ray on the node's split axis, a subtree skipped when its box
// starts beyond the closest hit so far, ties in t to the lower triangle index. GLSL only: the
// compute shaders that trace rays include it (whitted.comp, hemicube_specular.comp).
//
// The includer defines the functions declared below: `corner` (world corner k of a triangle),
// `frontOnly` (only its front can be hit) and the two counters (per box and per triangle test).
// LUZ_BVH_CLOSEST_HIT(name, nodes, indices), placed after the includer's buffers, then defines
// `Hit name(PreparedRay ray)` over the storage arrays `nodes` (Box) and `indices` (uint): one
// walk serves every BVH a shader has.
#ifndef LUZ_SHARED_BVH_TRACE_H
#define LUZ_SHARED_BVH_TRACE_H

#ifdef __cplusplus
#error "shared/bvh_trace.h is GLSL only (the CPU walk is raytrace/accel/bvh.cpp)"
#endif

#include "shared/ray_math.h"

vec3 corner(uint triangle, uint k);
bool frontOnly(uint triangle);
void bvhCountBox();
void bvhCountTriangle();

// BvhNode and ObjectBox share this layout (raytrace/accel/bvh.h, raytrace/accel/brute_force.h).
struct Box {
    vec3 boxMin;
    uint a;  // bvh: second child or first index; none: first index
    vec3 boxMax;
    uint b;  // bvh: count << 2 | axis; none: count
};

// Bvh::build caps the depth at kBvhMaxDepth = 60 (raytrace/accel/bvh.h).
const uint kBvhTraversalStack = 64u;
// No triangle (the CPU's RayHit without a hit).
const uint kBvhNoTriangle = 0xffffffffu;

struct PreparedRay {
    vec3 origin;
    vec3 dir;
    vec3 invDir;
    float tMin;
    float tMax;
    uvec3 negative;
    ivec3 axes;
    vec3 shear;
};

struct Hit {
    float t;
    uint triangle;
    float u;
    float v;
};

PreparedRay prepareRay(vec3 origin, vec3 dir, float tMin, float tMax) {
    PreparedRay p;
    p.origin = origin;
    p.dir = dir;
    p.tMin = tMin;
    p.tMax = tMax;
    for (int i = 0; i < 3; ++i) {
        p.invDir[i] = raySafeInverse(dir[i]);
        p.negative[i] = floatBitsToUint(dir[i]) >> 31u;
    }
    rayShear(dir, p.axes, p.shear);
    return p;
}

// Tests one triangle and keeps the closer hit; ties in t go to the lower index (as on the CPU).
void updateClosest(PreparedRay ray, uint index, inout Hit best) {
    bvhCountTriangle();
    float t, u, v;
    if (!rayTriangleWatertight(corner(index, 0u) - ray.origin, corner(index, 1u) - ray.origin,
                               corner(index, 2u) - ray.origin, ray.axes, ray.shear, frontOnly(index), ray.tMin, best.t,
                               t, u, v))
        return;
    if (t < best.t || index < best.triangle) best = Hit(t, index, u, v);  // t == best.t only on a tie
}

// An empty BVH (no nodes) is the caller's to skip: the walk reads the root.
#define LUZ_BVH_CLOSEST_HIT(name, nodes, indices)                                                            \
    Hit name(PreparedRay ray) {                                                                              \
        Hit best = Hit(ray.tMax, kBvhNoTriangle, 0.0, 0.0);                                                  \
        uint stack[kBvhTraversalStack];                                                                      \
        uint sp = 0u;                                                                                        \
        uint node = 0u;                                                                                      \
        for (;;) {                                                                                           \
            Box n = nodes[node];                                                                             \
            bvhCountBox();                                                                                   \
            float tEnter;                                                                                    \
            /* Inclusive of best.t: a box starting exactly at the closest hit may hold a tie. */            \
            if (raySlabTest(ray.origin, ray.invDir, ray.tMin, n.boxMin, n.boxMax, best.t, tEnter)) {         \
                uint count = n.b >> 2u;                                                                      \
                if (count != 0u) {                                                                           \
                    for (uint i = n.a; i < n.a + count; ++i) updateClosest(ray, indices[i], best);           \
                } else {                                                                                     \
                    uint nearChild = node + 1u, farChild = n.a;                                              \
                    if (ray.negative[n.b & 3u] != 0u) {                                                      \
                        nearChild = n.a;                                                                     \
                        farChild = node + 1u;                                                                \
                    }                                                                                        \
                    stack[sp++] = farChild;                                                                  \
                    node = nearChild;                                                                        \
                    continue;                                                                                \
                }                                                                                            \
            }                                                                                                \
            if (sp == 0u) break;                                                                             \
            node = stack[--sp];                                                                              \
        }                                                                                                    \
        return best;                                                                                         \
    }

#endif
