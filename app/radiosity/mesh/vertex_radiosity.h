// Radiosity at mesh vertices for Gouraud shading: the area-weighted mean of the patches of the
// same surface that share the vertex (vertices are never shared across surfaces, so creases and
// material boundaries stay sharp); at a surface's boundary (its edges, contact cuts, corners) the
// value a linear fit over the patches around extrapolates to the vertex, since the mean there
// lags any variation towards the edge by half a patch (vertex_radiosity.cpp).
//
// Where a vertex belongs to a grouped patch (many small triangles under one B), that rule would
// give every interior vertex of the group the group's B, and the image would show flat plates
// with blurred seams. There the vertex gets Shepard's inverse-distance-squared interpolation
// (Shepard, "A two-dimensional interpolation function for irregularly-spaced data", 1968) of the
// B of the patches around it (those sharing the vertex and their neighbours), each taken at its
// centre: B varies smoothly across the group and equals a patch's B near its centre.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity);

}  // namespace luz
