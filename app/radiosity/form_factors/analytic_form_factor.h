// Closed-form form factor from a differential area to a polygon (Lambert's formula; see Baum,
// Rushmeier, Winget, "Improving Radiosity Solutions Through the Use of Analytically Determined
// Form-Factors", SIGGRAPH 1989): F = 1/(2 pi) sum_k gamma_k n . (R_k x R_k+1) / |R_k x R_k+1|,
// for the part of the polygon in front of the differential area, ignoring occlusion.
#pragma once

#include <span>

#include <glm/glm.hpp>

namespace luz {

// p, n: the differential area's position and unit normal; polygon: its corners (3 or 4, planar).
double pointToPolygonFormFactor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon);

}  // namespace luz
