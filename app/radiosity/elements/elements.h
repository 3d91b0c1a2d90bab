// Patches and elements (Cohen, Greenberg, Immel & Brock, "An Efficient Radiosity Approach for
// Realistic Image Synthesis", IEEE CG&A 1986, substructuring): light is shot from the coarse
// patches of a PatchMesh and received by finer elements, each a piece of one patch. A patch's
// radiosity is the area-weighted mean of its elements'. The elements start as the patches
// themselves and are split four ways where the light needs it (radiosity/mesh/subdivision.h): a quad at
// its edge midpoints and centre, a triangle at its edge midpoints. Grouped patches (many small input
// triangles, radiosity/mesh/grouping.h) stay one element.
//
// A split that its neighbour across an edge does not make leaves a T-junction: the split point
// lies on the neighbour's whole edge. ElementMesh::midpoints records every split edge, so the
// Gouraud pass can mend them (radiosity/elements/element_display.h).
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

struct ElementMesh {
    // The elements as single-polygon patches (grouped patches as they are) with the patches'
    // material, surface and normal; vertices: the patches' plus every split point, per surface.
    PatchMesh mesh;
    std::vector<uint32_t> parent;  // the patch of each element
    std::vector<uint32_t> first;   // elements of patch p: [first[p], first[p + 1]), patches + 1 entries
    std::vector<uint8_t> level;    // times split from its patch (0: the patch itself)
    struct Midpoint {
        uint32_t a, b, m;  // vertex m was made as the midpoint of edge a-b
    };
    std::vector<Midpoint> midpoints;  // in the order they were made (a split point's ends come first)

    size_t size() const { return mesh.size(); }
    uint32_t patchCount() const { return uint32_t(first.size() - 1); }
    // The midpoint vertex of edge a-b, or kNoVertex when that edge was never split.
    static constexpr uint32_t kNoVertex = 0xffffffffu;
    uint32_t midpointOf(uint32_t a, uint32_t b) const;

    std::unordered_map<uint64_t, uint32_t> midpointIndex;  // edge key -> index into midpoints
};

// One element per patch: the uniform mesh, exactly the patches.
ElementMesh makeElements(const PatchMesh& patches);

// A vertex a split made: the mean of `count` existing vertices (an edge's ends, or a quad's corners).
struct SplitVertex {
    uint32_t vertex;
    std::array<uint32_t, 4> from;
    uint32_t count;
};

// Splits the elements flagged in `split` (one flag per element; grouped elements are never split)
// into four each. Elements stay ordered by patch. Returns, for each element of the new mesh, the
// index it had (a child: the element it was cut from) in the old one. made: the vertices added,
// in order (each from earlier ones), so values at vertices can be carried over by interpolation.
std::vector<uint32_t> splitElements(ElementMesh& elements, std::span<const uint8_t> split,
                                    std::vector<SplitVertex>* made = nullptr);

// The longest edge of element i, metres.
float longestEdge(const PatchMesh& mesh, uint32_t i);

}  // namespace luz
