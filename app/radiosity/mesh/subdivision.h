// Adaptive subdivision (Cohen, Greenberg, Immel & Brock 1986, section 4): after a solve, an element
// is split where its radiosity varies by more than a threshold, across its own corners or against
// its neighbours (the corner values are the area-weighted means of the elements around each
// corner, so a neighbour that differs shows at the shared corners). The measure is relative to the
// brightest non-emitting element (of all, if all emit), so the threshold does not depend on the scene's emission units:
// split e when max_c (max - min over {B_e, corner values}) > threshold * max_{e' not emitting} B_e'.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/elements.h"

namespace luz {

struct SubdivisionOptions {
    double threshold = 0.0;      // --subdivide-threshold; 0: no subdivision (the uniform mesh)
    float minElementSize = 0.0f;  // --min-element-size, metres: no child's longest edge below it
    uint32_t autoLevels = 3;     // without a minimum size: at most this many splits below a patch
};

// One flag per element: 1 where it should be split (never a grouped element). A light (rho 0, its
// own surface) has no variation, so it is not split.
std::vector<uint8_t> elementsToSplit(const ElementMesh& elements, std::span<const glm::dvec3> elementB,
                                     std::span<const glm::dvec3> emission, const SubdivisionOptions& options);

}  // namespace luz
