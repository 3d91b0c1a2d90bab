// Settings of a patches-and-elements solve (radiosity/elements/element_solver.h) and the callback that
// gives the elements their E, rho and area: shared by the shooting (element_stepper.h) and the
// split that refines the mesh without starting again (element_split.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/mesh/subdivision.h"

namespace luz {

struct ElementOptions {
    SubdivisionOptions subdivision;  // threshold 0: one element per patch, no subdivision
    uint32_t maxPasses = 8;          // subdivision passes at most (each may split every element once)
    // Re-gathering after a split: from the shooters that sent this fraction of all the power shot,
    // at most maxRegatherShooters of them (the emitters first: they make the sharp shadows). At
    // 0.5 the Cornell box re-gathered from its light alone, and the walls' light on the children
    // kept its coarse error (relative RMSE 0.088 at 500 patches against 0.069 at 0.8).
    double regatherCover = 0.8;
    uint32_t maxRegatherShooters = 32;
    // Where set, the children re-gather by shadow rays between regatherSamples points on each
    // child and on each emitting shooter, a quarter as many for the others
    // (radiosity/form_factors/ray_factors.h), not by the shooters' hemicubes: soft penumbrae, and no small
    // child lit through an occluder that no hemicube cell resolved. Per element, 16 rays leave
    // about 5 % RMS noise in an analytic penumbra and 64 rays 2 % (tests/elements_test.cpp); in
    // the trade study's images the two measured the same error (Cornell box at 500 patches and
    // threshold 0.0125: relative RMSE 0.0559 and 0.0558) at 1.4 and 2.5 CPU seconds.
    SegmentClearFn regatherRays;
    uint32_t regatherSamples = 16;
    size_t cacheBytes = size_t(256) << 20;  // rows kept (over the current elements) while they fit
    uint32_t prefetch = 1;           // rows made at once on a cache miss (the next shooters by power)
};

// E, rho and area per element (emission with the punctual lights' and the sky's first shots). It
// may update the elements' texture means (texturePatches) before reading them.
using ElementProblemFn = std::function<RadiosityProblem(PatchMesh& elements)>;

}  // namespace luz
