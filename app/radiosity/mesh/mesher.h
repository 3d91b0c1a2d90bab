// Cuts every surface of a scene into patches no larger than a size (or into about a requested
// number of patches, sizes in proportion to area), with vertices shared inside each surface so
// Gouraud interpolation has no cracks.
//
// A surface is a connected set of triangles of one primitive and material whose neighbours'
// normals agree within a crease angle. Pairs of coplanar triangles forming a convex quad are meshed
// as quad grids, the rest as triangle grids. Subdivision counts are chosen per edge class (edges
// that must agree: opposite sides of a quad, all sides of a triangle, and the two uses of a shared
// edge), so neighbouring elements always split a shared edge the same way: no T-junctions.
//
// Elements no longer than the patch size are not cut but grouped (radiosity/mesh/grouping.h): a
// patch is then several neighbouring small triangles of one surface with similar normals, so a
// model of 100 000 triangles meets a budget of a few thousand patches. A small element that
// shares an edge with a large one takes the large one's split points on it. With --max-patches
// the size is found by bisection: on an estimate of the group count first, then on the exact
// count within a few per cent.
//
// A model with more separate surfaces than --max-patches (a CAD assembly: every part's faces are
// surfaces of their own) cannot meet the budget that way; its patches are then clustered across
// surfaces and primitives, by proximity and orientation, down to the budget (radiosity/mesh/clustering.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "radiosity/mesh/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

struct MeshingOptions {
    float patchSize = 0.0f;       // metres; > 0 wins over maxPatches
    uint32_t maxPatches = 2000;   // used when patchSize <= 0: the largest mesh not above it
    size_t hardPatchLimit = 4'000'000;  // refuse (luz::Error) rather than allocate beyond this
    // Split patches along the lines where other surfaces touch or cross them and cull the parts
    // hidden inside closed geometry (contacts.h): no light leaks under a box standing on a floor.
    // With maxPatches, the grid is made coarser until the cut mesh fits the budget.
    bool resolveContacts = true;
};

PatchMesh meshScene(const Scene& scene, const MeshingOptions& options);

}  // namespace luz
