// Rays, flat triangle arrays, watertight ray-triangle test (Woop et al. 2013), robust ray origin offsets.
// Offsets: C. Wachter, N. Binder, "A Fast and Robust Method for Avoiding Self-Intersection", RTG ch. 6.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "shared/ray_math.h"

namespace luz {

constexpr uint32_t kNoTriangle = 0xffffffffu;
constexpr float kRayInfinity = std::numeric_limits<float>::infinity();

// Triangle flags (TriangleSoup::flags).
// kFrontOnly: only the front (counter-clockwise) side can be hit. Set on triangles of doubleSided
// materials, whose patch mesh has a twin triangle with the opposite winding for the other side.
constexpr uint32_t kFrontOnly = 1u;

// World-space triangles as flat arrays, the layout the GPU twin uploads: 3 corners per triangle,
// counter-clockwise front faces, and one flag word per triangle (may be empty: all zero).
struct TriangleSoup {
    std::vector<glm::vec3> corners;
    std::vector<uint32_t> flags;

    uint32_t size() const { return uint32_t(corners.size() / 3); }
    uint32_t flag(uint32_t triangle) const { return flags.empty() ? 0u : flags[triangle]; }
    const glm::vec3& corner(uint32_t triangle, uint32_t k) const { return corners[3 * size_t(triangle) + k]; }
};

// A ray: points origin + t dir for t in (tMin, tMax). dir need not be unit length; t is measured in
// units of |dir|.
struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};
    float tMin = 0.0f;
    float tMax = kRayInfinity;
};

// The closest (or any) hit: triangle index in the soup, ray parameter, barycentrics of corners 1, 2.
struct RayHit {
    float t = kRayInfinity;
    uint32_t triangle = kNoTriangle;
    float u = 0.0f;
    float v = 0.0f;
    bool hit() const { return triangle != kNoTriangle; }
};

// What a traversal did (summed over rays by the caller).
struct RayCounters {
    uint64_t boxTests = 0;
    uint64_t triangleTests = 0;
    uint64_t cellVisits = 0;  // grid cells walked by the DDA (the grid's counterpart of box tests)
    RayCounters& operator+=(const RayCounters& o) {
        boxTests += o.boxTests;
        triangleTests += o.triangleTests;
        cellVisits += o.cellVisits;
        return *this;
    }
};

// A ray with everything traversal precomputes: reciprocal direction for slab tests, direction signs
// for ordered traversal, and the shear of the watertight test.
struct PreparedRay {
    glm::vec3 origin{0.0f};
    glm::vec3 dir{0.0f};
    glm::vec3 invDir{0.0f};  // 1 / dir, with +-1e30 standing in for 1 / 0 (no NaN in slab tests)
    float tMin = 0.0f;
    float tMax = kRayInfinity;
    uint32_t dirNegative[3] = {0, 0, 0};
    int kx = 0, ky = 1, kz = 2;  // kz: the dominant axis of dir; (kx, ky) keep the winding
    float sx = 0.0f, sy = 0.0f, sz = 1.0f;
};

PreparedRay prepareRay(const Ray& ray);

// Watertight ray-triangle test (Woop et al. 2013, with the paper's double-precision fallback on
// edges). On a hit with tMin < t <= tMaxInclusive, writes t and the barycentrics u, v of corners
// 1 and 2 and returns true. frontOnly: a hit on the back (clockwise) side does not count.
bool intersectTriangle(const PreparedRay& ray, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                       bool frontOnly, float tMaxInclusive, float& t, float& u, float& v);

// Slab test against [boxMin, boxMax] over (tMin, tMaxInclusive]; writes the entry distance. The
// far distance is widened by 2 gamma(3) (PBRT) so rounding never drops a box a triangle touches.
// Inline: it is the inner loop of every traversal (a sixth of a default render's CPU time on a
// big model), and a call per box cost more than the test.
// shared::raySlabTest's arithmetic without its early exits: t0 only grows and t1 only shrinks from
// axis to axis (a NaN slab, 0 * inf, changes neither), so one test at the end gives the same answer,
// and traversal's mispredicted branch per axis is gone.
inline bool intersectBox(const PreparedRay& ray, const glm::vec3& boxMin, const glm::vec3& boxMax, float tMaxInclusive,
                         float& tEnter) {
    float t0 = ray.tMin, t1 = tMaxInclusive;
    for (int i = 0; i < 3; ++i) {
        float tNear = (boxMin[i] - ray.origin[i]) * ray.invDir[i];
        float tFar = (boxMax[i] - ray.origin[i]) * ray.invDir[i];
        const float lower = tNear > tFar ? tFar : tNear;
        tFar = tNear > tFar ? tNear : tFar;
        tFar *= 1.0f + 2.0f * shared::kRayGamma3;
        t0 = lower > t0 ? lower : t0;
        t1 = tFar < t1 ? tFar : t1;
    }
    tEnter = t0;
    return !(t0 > t1);
}

// Tests triangle `index` of the soup and keeps the closer hit in `best`; ties in t go to the lower
// triangle index, so every accelerator reports the same triangle.
inline bool updateClosest(const PreparedRay& ray, const TriangleSoup& soup, uint32_t index, RayHit& best,
                          RayCounters& counters) {
    ++counters.triangleTests;
    float t, u, v;
    if (!intersectTriangle(ray, soup.corner(index, 0), soup.corner(index, 1), soup.corner(index, 2),
                           (soup.flag(index) & kFrontOnly) != 0, best.t, t, u, v))
        return false;
    if (t < best.t || index < best.triangle) {  // t == best.t here only on a tie
        best = {t, index, u, v};
        return true;
    }
    return false;
}

// Unnormalized geometric normal of a triangle, cross(p1 - p0, p2 - p0) (points to the front side).
glm::vec3 triangleNormal(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2);

// Wachter & Binder's offset: moves p off its surface to the side n points to, by an integer number
// of ulps (256 |n_i|) per coordinate, or by scale / 65536 |n_i| for coordinates near zero
// (|p_i| < scale / 32), so it scales with the magnitude of the position. n: unit geometric normal
// on the wanted side. scale: the scene's size (offsetScale), so the fixed step near zero is the same
// fraction of a model in millimetres as in kilometres (Wachter & Binder's constants assume scale 1).
glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n, float scale = 1.0f);

// The power of two at or above the largest |coordinate| of the soup, at most 1 (1 for an empty
// soup): exact to multiply by. Scenes of a metre or more keep Wachter & Binder's constants (their
// fixed step is then at most 1.5e-5 of the scene); only smaller ones, where that step would be a
// visible fraction of the model (1.5 % of a 1 m model in kilometres), get a smaller one.
float offsetScale(const TriangleSoup& soup);

}  // namespace luz
