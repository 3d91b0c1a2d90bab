// No receiver gathers more than its hemisphere. Each shot's receiver factors F_ji (shooting.h) are
// scaled so the shooter delivers what its hemicube sees, which bounds every row; nothing bounds a
// column, what one receiver j collects over all shooters, sum_i F_ji, which physically is at most 1
// (the surfaces its hemisphere sees). The closed forms behind F_ji err high for some receivers:
// from a receiver's centre they sum every polygon of a clustered shooter, though the polygons
// overlap one another in its view; the shooter's hemicube judges their visibility from the
// shooter's centre, not from the receiver. Over hundreds of shooters a small receiver in a CAD
// assembly then collected up to three hemispheres, and in a furnace its B went 90 % above
// E / (1 - rho), past the physical bound (docs/cad_assemblies.md).
//
// balanceShots enforces the column bound on a full set of rows, the way matrix balancing does
// (Sinkhorn & Knopp 1967): columns above 1 are scaled down to 1, and each row gives what that
// took from it back to the receivers still below 1, in proportion to what they already take
// (each F_ji still at most min(1, A_i / A_j)), so a shot keeps delivering what its hemicube saw
// where there are receivers to take it. A few passes reach a fixed point; the last pass only
// scales columns, so on return no column exceeds 1 (up to float rounding) and no row delivers
// more than it did. Where every receiver of a row is full, the row delivers less: that light
// counts as leaving the scene (the ambient term's openness, ambient.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

struct ShotBalance {
    uint32_t passes = 0;           // column passes made
    uint32_t receiversAbove = 0;   // receivers whose factors summed above 1 before
    double largestColumn = 0.0;    // the largest sum_i F_ji before
    double delivered = 0.0;        // sum_i sum_j A_j F_ji after, over before (1: nothing lost)
};

// rows: mesh.size() rows of rowStride floats, row i's first mesh.size() entries F_ji for shooter i
// (the direct part; extended parts are added after, shooting.h). The diagonal is not touched.
ShotBalance balanceShots(const PatchMesh& mesh, std::span<float> rows, size_t rowStride);

}  // namespace luz
