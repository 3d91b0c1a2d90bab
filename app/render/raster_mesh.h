// The triangles the Gouraud pass draws: patch corners carrying radiance B / pi.
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "radiosity/patch_mesh.h"
#include "render/gouraud_raster.h"
#include "scene/scene.h"

namespace luz {

// vertexRadiosity: exitance at each PatchMesh vertex (W/m^2); shown as radiance B / pi.
RasterMesh makeRasterMesh(const Scene& scene, const PatchMesh& mesh, std::span<const glm::dvec3> vertexRadiosity);

}  // namespace luz
