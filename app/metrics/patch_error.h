// Per-patch error of a radiosity solution B against a reference solution of the same patches
// (e.g. Gaussian elimination to machine precision, or a finer hemicube), in the units the solvers'
// residual uses (relative to max B).
#pragma once

#include <cstddef>
#include <span>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

struct PatchError {
    size_t patches = 0;
    double maxReference = 0.0;       // max over patches and channels of the reference B
    double maxAbsoluteError = 0.0;   // max |B - B_ref| over patches and channels, / maxReference
    double rmsError = 0.0;           // area-weighted RMS of |B - B_ref| (all channels), / maxReference
    double meanRelativeError = 0.0;  // area-weighted mean of sum_c |B - B_ref| / sum_c B_ref (patches with B_ref > 0)
    size_t worstPatch = 0;           // where maxAbsoluteError is
};

// Throws luz::Error on a size mismatch or a non-finite value.
PatchError comparePatchRadiosity(std::span<const glm::dvec3> radiosity, std::span<const glm::dvec3> reference,
                                 const PatchMesh& mesh);

}  // namespace luz
