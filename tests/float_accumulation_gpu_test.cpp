// Float32 accumulation in GPU progressive refinement against float64 (docs/stability.md, "GPU
// progressive distribution: compensated"), on lavapipe with validation on. Each patch's B is the
// sum of every shot it received; near rho = 1 the late shots fall a few float32 ulps below B and
// plain addition loses up to half an ulp of B per shot, always in the same direction when the
// shots are alike. progressive_distribute.comp adds with Neumaier's compensated sum (Neumaier 1974)
// instead. This test makes that regime in seconds and asserts float32 = float64 per patch within
// the bound the compensated sum gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/solvers.h"
#include "support/radiosity_system.h"
#include "vk/context.h"

namespace luz {
namespace {

vk::Context& context() {
    static vk::Context c(test::validatedContext());
    return c;
}

// Worst over the patches in [first, last) and channels of |a - b| / |b|.
double worstRelativeDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, size_t first,
                               size_t last) {
    double worst = 0.0;
    for (size_t i = first; i < last; ++i)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[i][c] - b[i][c]) / std::abs(b[i][c]));
    return worst;
}

// The furnace (closed cube, 54 patches, L_e = 1, hemicube 64 matrix) at rho = 0.999 for 5 000 GPU
// shots (matrix columns, as GpuNearOneFurnace), in float32 and in float64. Patch 0 is made a late
// receiver: its area and its column of F (so F stays reciprocal, A_i F_ij = A_j F_ji) are scaled
// by 1e-8 and its emission by 1e6. Its power (1e-2 of a wall patch's) is never the largest, so it
// never shoots, and each shot it receives (rho F_0i dB_i, F_0i its unchanged row) is about 2e-8 of
// its B = 1e6 pi, a third of a float32 ulp, as the last shots of a furnace solved to unshot
// fraction 1e-4 are (docs/stability.md: 248 000 shots, 2.5 minutes): 4 200 of them (every shot
// but those from patch 0's own face), 8.4e-5 of its B in all. The wall patches' sums are the
// furnace's own, 5 000 shots long.
//
// Bound, float32 against float64 at every patch: the compensated sum of n positive terms is off by
// at most 2u + O(n u^2) of the sum (Higham, Accuracy and Stability of Numerical Algorithms, 4.3;
// u = 2^-24 = 6e-8, n u^2 = 2e-11 here): 1.2e-7. Each term rho F dB is two float32 products of
// float32 inputs that the float64 kernel makes exactly: 2u. The shots come from the unshot
// radiosity, a plain float32 sum of the at most 53 shots a patch received since it last shot
// (53u = 3.2e-6 worst case, carried into B linearly). In all 57u = 3.4e-6: allowed 4e-6.
// Measured: late receiver 3.1e-8, walls 4.5e-8. With plain float32 addition (the compensation
// dropped, measured by hand): late receiver 2.5e-5, six times the bound (it keeps only the terms
// that round up), walls 2.1e-6.
TEST(FloatAccumulation, ProgressiveFloatWithNeumaierSumsMatchesDoubleOnLateShots) {
    test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 60, 64);
    const uint32_t n = s.F.n;
    ASSERT_EQ(n, 54u);
    for (auto& r : s.problem.rho) r = glm::dvec3(0.999);
    constexpr double kScale = 1e-8, kBright = 1e6;
    s.mesh.patches[0].area *= float(kScale);
    s.problem.area[0] *= kScale;
    for (uint32_t i = 0; i < n; ++i) s.F.values[size_t(i) * n + 0] *= float(kScale);
    s.problem.emission[0] *= kBright;
    SolveOptions o;
    o.tolerance = 1e-9;  // never reached: the run stops at the shot limit, the same for both
    o.maxIterations = 5000;
    MatrixColumnSource columns(context(), s.F);
    SolveResult r[2];
    for (int f64 = 0; f64 < 2; ++f64) {
        ProgressiveGpuOptions g;
        g.float64 = f64 != 0;
        r[f64] = solveProgressiveGpu(context(), s.mesh, s.problem, columns.source(), o, g);
        ASSERT_EQ(r[f64].iterations, 5000u) << r[f64].message;
        ASSERT_EQ(r[f64].radiosity.size(), n);
    }
    const double late = worstRelativeDifference(r[0].radiosity, r[1].radiosity, 0, 1);
    const double walls = worstRelativeDifference(r[0].radiosity, r[1].radiosity, 1, n);
    // What patch 0 received, over its B: the terms' share, to show they are there.
    const double received = (r[1].radiosity[0].x - s.problem.emission[0].x) / r[1].radiosity[0].x;
    std::printf("float32 vs float64 after 5000 shots: late receiver %.3g (received %.3g of its B), walls %.3g\n", late,
                received, walls);
    EXPECT_GT(received, 5e-5);  // the ~4 200 terms of ~2e-8 of B each arrived (8.4e-5 in float64)
    EXPECT_LT(late, 4e-6);
    EXPECT_LT(walls, 4e-6);
    EXPECT_EQ(context().validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
