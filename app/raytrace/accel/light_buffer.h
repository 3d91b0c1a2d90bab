// The light buffer of E. Haines and D. Greenberg, "The Light Buffer: A Shadow-Testing Accelerator"
// (IEEE CG&A 6(9), 1986): a direction cube around a point light whose cells list, sorted by their
// distance from the light, every triangle that may cover some direction of the cell. A shadow ray
// from a point to the light runs along one direction, so it tests only its cell's list, in order,
// and stops at the first hit, or as soon as a candidate starts beyond the point (none nearer can
// follow).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/ray.h"

namespace luz {

struct LightBufferStats {
    uint32_t resolution = 0;   // cells per cube face side
    uint64_t entries = 0;      // (cell, triangle) pairs over every cell
    uint32_t longestList = 0;
    double buildSeconds = 0.0;
};

class LightBuffer {
public:
    LightBuffer() = default;
    // resolution 0: chosen from the triangle count (about 2 sqrt(T / 6) per side, 8..256).
    static LightBuffer build(const TriangleSoup& soup, const glm::vec3& lightPosition, uint32_t resolution = 0);

    // Whether a triangle blocks the shadow ray `ray`, which must end at the light:
    // ray.origin + ray.dir = the light position, hits counted in (ray.tMin, ray.tMax] as anyHit does.
    // Tests the same triangles with the same watertight test as the BVH, so the answer is the BVH's.
    bool occluded(const Ray& ray, const TriangleSoup& soup, RayCounters& counters) const;

    // Cell of a direction from the light (any length > 0): face * res^2 + row * res + column.
    uint32_t cellOf(const glm::vec3& direction) const;
    // Triangles listed in one cell, nearest first.
    uint32_t listSize(uint32_t cell) const { return cellStart_[cell + 1] - cellStart_[cell]; }

    const glm::vec3& position() const { return position_; }
    // The arrays as built, for the GPU tracer's upload (raytrace/whitted_gpu): per cell the range
    // [cellStarts()[c], cellStarts()[c + 1]) of triangles() / nearDistances(), 6 resolution()^2 cells.
    uint32_t resolution() const { return resolution_; }
    const std::vector<uint32_t>& cellStarts() const { return cellStart_; }
    const std::vector<uint32_t>& triangles() const { return triangles_; }
    const std::vector<float>& nearDistances() const { return nearDistance_; }
    const LightBufferStats& stats() const { return stats_; }
    bool empty() const { return cellStart_.empty(); }

private:
    glm::vec3 position_{0.0f};
    uint32_t resolution_ = 0;
    std::vector<uint32_t> cellStart_;     // 6 res^2 + 1 offsets into triangles_ / nearDistance_
    std::vector<uint32_t> triangles_;     // per cell, nearest first
    std::vector<float> nearDistance_;     // lower bound of the triangle's distance from the light
    LightBufferStats stats_;
};

}  // namespace luz
