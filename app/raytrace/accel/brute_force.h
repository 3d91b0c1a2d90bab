// The `none` accelerator: every triangle tested, behind one box per object (Whitted 1980's bounds).
// For checking the BVH and the grid, not for speed.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/ray.h"

namespace luz {

struct ObjectBox {
    glm::vec3 boxMin{0.0f};
    uint32_t first = 0;  // into BruteForce::triangleIndices
    glm::vec3 boxMax{0.0f};
    uint32_t count = 0;
};

struct BruteForce {
    std::vector<ObjectBox> objects;
    std::vector<uint32_t> triangleIndices;  // grouped by object, ascending within each

    // objectOfTriangle: one object id per triangle (empty: one object holding everything).
    static BruteForce build(const TriangleSoup& soup, std::span<const uint32_t> objectOfTriangle = {});

    RayHit closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;
    bool anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;
};

}  // namespace luz
