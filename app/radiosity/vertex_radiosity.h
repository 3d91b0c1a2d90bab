// Radiosity at mesh vertices for Gouraud shading: the area-weighted mean of the patches of the
// same surface that share the vertex (vertices are never shared across surfaces, so creases and
// material boundaries stay sharp).
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/patch_mesh.h"

namespace luz {

std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity);

}  // namespace luz
