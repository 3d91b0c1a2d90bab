// Cuts every surface of a scene into patches no larger than a size (or into about a requested
// number of patches, sizes in proportion to area), with vertices shared inside each surface so
// Gouraud interpolation has no cracks.
//
// A surface is a connected set of triangles of one primitive and material whose neighbours'
// normals agree within a crease angle. Pairs of coplanar triangles forming a convex quad are meshed
// as quad grids, the rest as triangle grids. Subdivision counts are chosen per edge class (edges
// that must agree: opposite sides of a quad, all sides of a triangle, and the two uses of a shared
// edge), so neighbouring elements always split a shared edge the same way: no T-junctions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "radiosity/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

struct MeshingOptions {
    float patchSize = 0.0f;       // metres; > 0 wins over maxPatches
    uint32_t maxPatches = 2000;   // used when patchSize <= 0: the largest mesh not above it
    size_t hardPatchLimit = 4'000'000;  // refuse (luz::Error) rather than allocate beyond this
};

PatchMesh meshScene(const Scene& scene, const MeshingOptions& options);

}  // namespace luz
