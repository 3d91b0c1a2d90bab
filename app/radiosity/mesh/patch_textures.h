// Textured materials on patches: each patch's reflectance and emission become the material's
// factors times the texture's mean over the patch (the constant-radiosity element sees only that
// mean), and each patch corner gets texture coordinates so the raster pass can show texture
// detail finer than the patches, as a lightmap does: displayed radiance = the patch's irradiance
// (interpolated) times the texel's reflectance / pi, plus the texel's emission.
//
// The patch mesh does not keep which input triangle a patch came from (meshing welds, groups and
// subdivides), so each sample point on a patch is projected back onto the input triangles of its
// material by a short ray along the patch normal (BVH), and the texture coordinates are
// interpolated there. The mean is a midpoint rule on an n x n grid of equal parts of the patch,
// n = 2 x the texels across the patch (4..32), so each texel is sampled about four times.
#pragma once

#include "radiosity/mesh/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

// Fills mesh.texturing (clears it when no patch's material is textured).
void texturePatches(const Scene& scene, PatchMesh& mesh);

}  // namespace luz
