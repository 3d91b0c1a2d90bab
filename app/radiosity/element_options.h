// Settings of a patches-and-elements solve (radiosity/element_solver.h) and the callback that
// gives the elements their E, rho and area: shared by the shooting (element_stepper.h) and the
// split that refines the mesh without starting again (element_split.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "radiosity/patch_mesh.h"
#include "radiosity/problem.h"
#include "radiosity/subdivision.h"

namespace luz {

struct ElementOptions {
    SubdivisionOptions subdivision;  // threshold 0: one element per patch, no subdivision
    uint32_t maxPasses = 8;          // subdivision passes at most (each may split every element once)
    // Re-gathering after a split: from the shooters that sent this fraction of all the power shot,
    // at most maxRegatherShooters of them (the emitters first: they make the sharp shadows).
    double regatherCover = 0.5;
    uint32_t maxRegatherShooters = 32;
    size_t cacheBytes = size_t(256) << 20;  // rows kept (over the current elements) while they fit
    uint32_t prefetch = 1;           // rows made at once on a cache miss (the next shooters by power)
};

// E, rho and area per element (emission with the punctual lights' and the sky's first shots). It
// may update the elements' texture means (texturePatches) before reading them.
using ElementProblemFn = std::function<RadiosityProblem(PatchMesh& elements)>;

}  // namespace luz
