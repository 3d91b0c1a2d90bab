// The triangles the Gouraud pass draws: patch corners carrying radiance B / pi, and for textured
// materials (radiosity/mesh/patch_textures.h) irradiance / pi with texture coordinates, so the fragment
// stage shows irradiance x texel reflectance / pi + texel emission (a lightmap).
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "render/raster/gouraud_raster.h"
#include "scene/scene.h"

namespace luz {

// vertexRadiosity: exitance at each PatchMesh vertex (W/m^2); shown as radiance B / pi.
// vertexIrradiance: irradiance H at each vertex (vertexRadiosity of patchIrradiance); when given
// and the mesh has textured patches, their corners carry H / pi and texture coordinates instead.
// Every triangle has its own three vertices, in PatchMesh::triangleIndices() order.
// packTextures false leaves out.textures empty, for callers that keep the pack of an earlier
// mesh (luz view redraws the vertices every frame of a solve; the textures never change).
RasterMesh makeRasterMesh(const Scene& scene, const PatchMesh& mesh, std::span<const glm::dvec3> vertexRadiosity,
                          std::span<const glm::dvec3> vertexIrradiance = {}, bool packTextures = true);

// Per patch, what the raster pass multiplies by the texel: H_i = (B_i - pi L_e,i) / rho_i on
// textured patches (0 where rho_i is 0), B_i elsewhere (those patches are not drawn from it).
// emissionScale (per material, empty: all 1): luz view's sliders, which scaled L_e in the solve.
std::vector<glm::dvec3> patchIrradiance(const PatchMesh& mesh, std::span<const glm::dvec3> radiosity,
                                        std::span<const float> emissionScale = {});

// H per vertex (vertexRadiosity of patchIrradiance) for makeRasterMesh and addTraceTextures; empty
// when the mesh has no textured patch, so untextured scenes pay nothing.
std::vector<glm::dvec3> texturedVertexIrradiance(const PatchMesh& mesh, std::span<const glm::dvec3> radiosity,
                                                 std::span<const float> emissionScale = {});

// The pack's material records with each material's L_e factor times emissionScale[m] (from
// `original`, the records as packed), so the drawn emission texels follow luz view's sliders.
void scaleTextureEmission(TexturePack& pack, std::span<const glm::vec4> original, std::span<const float> emissionScale);

}  // namespace luz
