// Triangle BVH built with binned SAH (Wald 2007), flattened depth-first into a POD array for CPU and GPU.
// I. Wald, "On fast construction of SAH-based bounding volume hierarchies", IEEE RT 2007.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/ray.h"

namespace luz {

// 32 bytes, two (vec3, uint) pairs: the std430 layout the GPU twin reads as two uvec4/vec4.
// Depth-first order: an interior node's first child is the next node in the array.
struct BvhNode {
    glm::vec3 boxMin{0.0f};
    uint32_t childOrFirst = 0;  // interior: index of the second child; leaf: first Bvh::triangleIndices entry
    glm::vec3 boxMax{0.0f};
    uint32_t countAxis = 0;     // leaf: triangle count << 2 (count > 0); interior: split axis (0, 1, 2)

    bool leaf() const { return (countAxis >> 2) != 0; }
    uint32_t count() const { return countAxis >> 2; }
    uint32_t axis() const { return countAxis & 3u; }
};
static_assert(sizeof(BvhNode) == 32, "BvhNode is shared with the GPU layout");

struct BvhBuildOptions {
    uint32_t bins = 16;              // SAH bins per axis (Wald 2007 uses 8 to 32)
    uint32_t maxLeafTriangles = 4;   // a node with more is always split (unless at kBvhMaxDepth)
    float traversalCost = 1.0f;      // cost of one node visit relative to one triangle test
};

// Deeper nodes become leaves whatever their size, so traversal stacks of 64 entries never overflow.
constexpr uint32_t kBvhMaxDepth = 60;

struct Bvh {
    std::vector<BvhNode> nodes;            // nodes[0] is the root (empty: no triangles)
    std::vector<uint32_t> triangleIndices;  // leaf ranges index into this; entries are soup triangles
    uint32_t depth = 0;                     // levels below the root
    uint32_t leafCount = 0;

    static Bvh build(const TriangleSoup& soup, const BvhBuildOptions& options = {});

    // Closest hit in (tMin, tMax]: nearer child first by the sign of the ray direction on the node's
    // split axis; a subtree is skipped when its box starts beyond the closest hit so far.
    RayHit closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;
    // Any hit in (tMin, tMax] (shadow rays): stops at the first.
    bool anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const;
};

}  // namespace luz
