// Radiosity at mesh vertices for Gouraud shading: the area-weighted mean of the patches of the
// same surface that share the vertex (vertices are never shared across surfaces, so creases and
// material boundaries stay sharp).
//
// Boundary vertices (corner angles summing to less than 2 pi: a surface's edge, a contact cut, a
// corner) get the value at the vertex of the weighted least-squares plane B = a + g . t through
// the B of the patches around them (those sharing the vertex and their neighbours), t in the
// surface's plane: the mean of the patches sharing it stands half a patch inside, so wherever B
// varies towards an edge (the darkening into a room's corner, the light falling off along a
// wall) the mean lags it by half a patch's change. As the boundary extrapolation of Cohen,
// Greenberg, Immel & Brock 1986 ("An efficient radiosity approach for realistic image
// synthesis": B_edge = 2 B_patch - B_inside), fitted so it works on any polygons. Clamped to the
// patches' range widened by half of it each way (and to >= 0), so one odd patch cannot throw an
// edge far off; a uniform B stays exact.
//
// Where a vertex belongs to a grouped patch (many small triangles under one B), that rule would
// give every interior vertex of the group the group's B, and the image would show flat plates
// with blurred seams. There the vertex gets Shepard's inverse-distance-squared interpolation
// (Shepard, "A two-dimensional interpolation function for irregularly-spaced data", 1968) of the
// B of the patches around it (those sharing the vertex and their neighbours), each taken at its
// centre: B varies smoothly across the group and equals a patch's B near its centre.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

// Every rule above is linear in the patch values (but for the boundary clamp), so each vertex is a
// fixed weighted sum of a few patches, made once for a mesh: the window, which interpolates anew
// whenever the solution moves, keeps one and pays only the sums.
class VertexInterpolation {
public:
    explicit VertexInterpolation(const PatchMesh& mesh);
    // Values at the mesh's vertices of the per-patch values (radiosity, irradiance...).
    std::vector<glm::dvec3> operator()(std::span<const glm::dvec3> patchValue) const;

private:
    struct Term {
        uint32_t patch;
        double weight;
    };
    size_t patches_;
    std::vector<uint32_t> first_;    // vertex v's terms: terms_[first_[v] .. first_[v + 1])
    std::vector<Term> terms_;
    std::vector<double> divisor_;    // per vertex: the sum of its weights (1 for a fit)
    std::vector<uint32_t> clamped_;  // the extrapolated vertices
};

// VertexInterpolation(mesh)(patchRadiosity), for a single use.
std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity);

}  // namespace luz
