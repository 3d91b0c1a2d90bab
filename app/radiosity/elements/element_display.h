// Gouraud shading over elements without cracks or seams at T-junctions. Where an element was split
// and its neighbour across the edge a-b was not, the split point m lies on the neighbour's whole
// edge (a hanging vertex). Two things mend it, as for the cuts of radiosity/mesh/contacts.h:
// - colour: m takes the value interpolated along the big edge, (B_a + B_b) / 2, instead of the
//   area-weighted mean of its elements (Baum, Mann, Smith & Winget 1991 constrain T-vertices the
//   same way), so both sides of the edge show the same linear ramp and no seam; where a finer
//   neighbour split a half again, that point takes the mean of the half's ends, and so on down;
// - geometry: the big element is drawn as a fan around its centre through its corners and its
//   hanging vertices, the centre taking the mean of the corners' values (the bilinear value at a
//   quad's centre, the linear one at a triangle's centroid), so the raster mesh has no
//   T-junctions and no pixel cracks along the edge. (A fan from a corner cannot include a hanging
//   vertex on that corner's own edges.)
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/elements.h"

namespace luz {

// The split points that lie inside an element's whole edge (at any depth of splitting along it:
// each with the ends of the half it split), in the order they were made.
std::vector<ElementMesh::Midpoint> hangingVertices(const ElementMesh& elements);

// B per vertex of elements.mesh: vertexRadiosity (area-weighted, per surface), then every hanging
// vertex set to the mean of its edge's ends, coarse edges first.
std::vector<glm::dvec3> elementVertexRadiosity(const ElementMesh& elements, std::span<const glm::dvec3> elementB);

// What the raster and ray passes draw: one patch per element, in element order, on the elements'
// vertices plus one centre per element with hanging vertices, which becomes a fan of triangles
// (its first triangle the Patch, the rest extra polygons). For drawing only: use its own vertex
// radiosity, not vertexRadiosity (which would treat a fan as a grouped patch).
struct ElementDisplay {
    PatchMesh mesh;
    std::vector<glm::dvec3> vertexRadiosity;  // per vertex of mesh
};
ElementDisplay elementDisplay(const ElementMesh& elements, std::span<const glm::dvec3> elementB);

}  // namespace luz
