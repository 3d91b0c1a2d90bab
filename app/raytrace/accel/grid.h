// Uniform 3D grid over triangles, flat (cell offsets + index array), 3D-DDA of Amanatides & Woo 1987.
// J. Amanatides, A. Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/ray.h"

namespace luz {

struct GridBuildOptions {
    float cellsPerTriangle = 3.0f;  // about this many cells in all per triangle (2 to 4 is usual)
    uint32_t maxResolution = 256;   // per axis
};

struct UniformGrid {
    glm::vec3 boundsMin{0.0f};
    glm::vec3 boundsMax{0.0f};
    glm::uvec3 resolution{0u};       // cells per axis (0: no triangles)
    glm::vec3 cellSize{1.0f};
    glm::vec3 invCellSize{1.0f};
    // Cell (x, y, z) is index x + resolution.x (y + resolution.y z); its triangles are
    // cellTriangles[cellOffsets[i] .. cellOffsets[i + 1]).
    std::vector<uint32_t> cellOffsets;
    std::vector<uint32_t> cellTriangles;

    // Resolution per axis proportional to the bounds' extents, about cbrt(cellsPerTriangle * N)
    // for a cube. A triangle is listed in every cell its bounding box overlaps and its plane crosses
    // (both tests slightly widened, so membership is conservative).
    static UniformGrid build(const TriangleSoup& soup, const GridBuildOptions& options = {});

    // Walks the cells the ray crosses in order and stops at the first cell that contains the
    // closest hit so far (a hit beyond the cell's exit may be beaten in a later cell).
    // counters.boxTests counts the one test against the grid's bounds.
    RayHit closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;
    bool anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;

    uint32_t cellCount() const { return resolution.x * resolution.y * resolution.z; }
};

}  // namespace luz
