// Brute-force ray casting behind per-object bounding boxes (bounding volumes as in Whitted 1980).
// The reference the BVH and the grid are checked against.
#include "raytrace/accel/brute_force.h"

#include <algorithm>

namespace luz {

BruteForce BruteForce::build(const TriangleSoup& soup, std::span<const uint32_t> objectOfTriangle) {
    BruteForce b;
    const uint32_t n = soup.size();
    if (n == 0) return b;
    const bool grouped = objectOfTriangle.size() == n;
    uint32_t objectCount = 1;
    if (grouped)
        for (uint32_t id : objectOfTriangle) objectCount = std::max(objectCount, id + 1);
    std::vector<uint32_t> offsets(size_t(objectCount) + 1, 0u);
    for (uint32_t t = 0; t < n; ++t) ++offsets[(grouped ? objectOfTriangle[t] : 0u) + 1];
    for (size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
    b.triangleIndices.resize(n);
    std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (uint32_t t = 0; t < n; ++t) b.triangleIndices[cursor[grouped ? objectOfTriangle[t] : 0u]++] = t;
    for (uint32_t o = 0; o < objectCount; ++o) {
        if (offsets[o] == offsets[o + 1]) continue;  // an id with no triangles
        ObjectBox box;
        box.boxMin = glm::vec3(kRayInfinity);
        box.boxMax = glm::vec3(-kRayInfinity);
        box.first = offsets[o];
        box.count = offsets[o + 1] - offsets[o];
        for (uint32_t i = box.first; i < box.first + box.count; ++i)
            for (uint32_t k = 0; k < 3; ++k) {
                box.boxMin = glm::min(box.boxMin, soup.corner(b.triangleIndices[i], k));
                box.boxMax = glm::max(box.boxMax, soup.corner(b.triangleIndices[i], k));
            }
        b.objects.push_back(box);
    }
    return b;
}

RayHit BruteForce::closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    RayHit best;
    best.t = ray.tMax;
    for (const ObjectBox& o : objects) {
        ++counters.boxTests;
        float tEnter;
        if (!intersectBox(ray, o.boxMin, o.boxMax, best.t, tEnter)) continue;
        for (uint32_t i = o.first; i < o.first + o.count; ++i)
            updateClosest(ray, soup, triangleIndices[i], best, counters);
    }
    if (!best.hit()) best.t = kRayInfinity;
    return best;
}

bool BruteForce::anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    for (const ObjectBox& o : objects) {
        ++counters.boxTests;
        float tEnter;
        if (!intersectBox(ray, o.boxMin, o.boxMax, ray.tMax, tEnter)) continue;
        for (uint32_t i = o.first; i < o.first + o.count; ++i) {
            const uint32_t t = triangleIndices[i];
            ++counters.triangleTests;
            float th, u, v;
            if (intersectTriangle(ray, soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2),
                                  (soup.flag(t) & kFrontOnly) != 0, ray.tMax, th, u, v))
                return true;
        }
    }
    return false;
}

}  // namespace luz
