// Groups small mesh elements (triangles or quads smaller than the patch size) into patches, so a
// model with far more triangles than the patch budget solves with about the budget's patches.
//
// After Willmott, Heckbert & Garland, "Face Cluster Radiosity" (EGWR 1999), which solves
// radiosity on clusters of a fine model's faces instead of on the faces, with clusters grown as
// in Cohen-Steiner, Alliez & Desbrun, "Variational Shape Approximation" (SIGGRAPH 2004): seeds,
// then a simultaneous flood from all seeds through edge-adjacent faces in order of distance to
// the seed (a discrete Voronoi partition: compact regions). One flooding pass, no Lloyd
// iterations. A face joins a region only when it is of the same surface (same material, side
// and primitive: surfaces are split at creases already), its normal is within a cone of the
// seed's, the region stays within an area bound and the face within a radius of the seed.
// Seeds: on a grid of the patch size, the face nearest each cell's centre; faces no region could
// take seed further regions, one at a time, in index order. Regions far below the area bound are
// finally merged into a neighbour that has room. Deterministic: no hashing order or threads.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

struct GroupElement {
    std::array<uint32_t, 4> v{};  // vertex ids into the positions, counter-clockwise
    uint32_t count = 3;           // 3 or 4
    uint32_t surface = 0;         // elements of different surfaces never share a group
};

struct GroupingSettings {
    float size = 1.0f;           // patch size, metres: groups up to size^2 in area, seed spacing size
    float coneDegrees = 20.0f;   // a member's normal within this of its seed's
    float radiusFactor = 1.0f;   // a member's centroid within radiusFactor * size of its seed's
};

constexpr uint32_t kUngrouped = UINT32_MAX;

// Elements sharing an edge (the same two vertex ids) and a surface are neighbours. The
// size-independent part (areas, normals, adjacency) is computed once; group() then runs per size.
class ElementGrouper {
public:
    ElementGrouper(std::span<const glm::vec3> positions, std::span<const GroupElement> elements);

    // Group of each element (0 .. *groupCount - 1), kUngrouped where eligible[i] is false.
    // Every group is edge-connected.
    std::vector<uint32_t> group(std::span<const uint8_t> eligible, const GroupingSettings& settings,
                                uint32_t* groupCount) const;

private:
    struct Face {
        glm::vec3 centroid;
        glm::vec3 normal;
        float area;
    };
    std::vector<Face> faces_;
    std::vector<uint32_t> surface_;
    std::vector<uint32_t> first_, adjacency_;  // neighbours of i: adjacency_[first_[i] .. first_[i + 1])
};

}  // namespace luz
