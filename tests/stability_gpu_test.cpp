// The GPU radiosity solvers at the numerical extremes (issue 7 item 4), on lavapipe with
// validation on: furnaces at rho = 0.99 and 0.999 and emission scaled by 1e-6 and 1e6, for GPU
// Jacobi and GPU progressive refinement, each in float and in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/jacobi_gpu.h"
#include "radiosity/progressive_gpu.h"
#include "radiosity/solvers.h"
#include "support/patch_builder.h"
#include "support/radiosity_system.h"
#include "vk/context.h"

namespace luz {
namespace {

bool allFinite(const std::vector<glm::dvec3>& B) {
    return std::all_of(B.begin(), B.end(), [](const glm::dvec3& b) {
        return std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z);
    });
}

double worstRelativeError(const std::vector<glm::dvec3>& B, double expected) {
    double worst = 0.0;
    for (const auto& b : B)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(b[c] - expected) / expected);
    return worst;
}

// One validated context for the whole binary (creating one costs ~0.3 s on lavapipe).
vk::Context& context() {
    static vk::Context c(test::validatedContext());
    return c;
}

enum class GpuSolver { jacobi, progressive };

SolveResult solveOnGpu(GpuSolver solver, bool f64, const test::RadiositySystem& s, const RadiosityProblem& problem,
                       const SolveOptions& o) {
    if (solver == GpuSolver::jacobi) {
        GpuSolveOptions g;
        g.float64 = f64;
        g.checkEvery = 64;
        return solveJacobiGpu(context(), s.F, problem, o, g);
    }
    // Shots deliver the matrix's columns (F_ji): the very system the Jacobi solver solves.
    MatrixColumnSource columns(context(), s.F);
    ProgressiveGpuOptions g;
    g.float64 = f64;
    return solveProgressiveGpu(context(), s.mesh, problem, columns.source(), o, g);
}

// The furnace (closed cube, 54 patches, L_e = 1 everywhere) with every rho set near 1; B must be
// pi / (1 - rho) within 1e-3 relative if the solver says it converged (rows of F sum to 1 within
// 2e-7: 2e-4 relative at rho = 0.999), else the solver must say it stopped at its limit. Default
// tolerance (1e-3) and limits, as a user gets them. Never a NaN.
class GpuNearOneFurnace : public ::testing::TestWithParam<std::tuple<double, GpuSolver, bool>> {};

TEST_P(GpuNearOneFurnace, ConvergesWithinOneInAThousandOrSaysItStopped) {
    const auto [rho, solver, f64] = GetParam();
    test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 60, 64);
    for (auto& r : s.problem.rho) r = glm::dvec3(rho);
    ASSERT_LT(test::worstRowSumError(s.F.values, s.F.n), 2e-7);
    const double expected = std::numbers::pi / (1.0 - rho);
    const SolveResult r = solveOnGpu(solver, f64, s, s.problem, SolveOptions{});
    ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
    const double error = worstRelativeError(r.radiosity, expected);
    std::printf("rho %.3f %s: %s; worst relative error %.3g\n", rho, f64 ? "double" : "float", r.message.c_str(), error);
    if (r.converged) {
        EXPECT_LT(error, 1e-3) << r.message;
    } else {
        EXPECT_NE(r.message.find("without converging"), std::string::npos) << r.message;
        EXPECT_EQ(r.iterations, solver == GpuSolver::progressive ? kDefaultShotsPerPatch * s.F.n : kDefaultMaxSweeps)
            << r.message;
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

INSTANTIATE_TEST_SUITE_P(FloatAndDouble, GpuNearOneFurnace,
                         ::testing::Combine(::testing::Values(0.99, 0.999),
                                            ::testing::Values(GpuSolver::progressive), ::testing::Bool()));
// Jacobi at 0.999 needs ~7 000 sweeps (~1 ms of dispatch each on lavapipe): float only there, the
// precision at risk (double at 0.999 measured: 6 911 sweeps, error 9.8e-4, as the CPU's).
INSTANTIATE_TEST_SUITE_P(Jacobi, GpuNearOneFurnace,
                         ::testing::Values(std::tuple{0.99, GpuSolver::jacobi, false},
                                           std::tuple{0.99, GpuSolver::jacobi, true},
                                           std::tuple{0.999, GpuSolver::jacobi, false}));

// Emission x1e-6 and x1e6 on the Cornell box: float32 keeps its relative precision from 1e-38
// to 1e38 and every stop test is relative, so B / scale must match the unscaled solve within
// 1e-4 of max B (float: a few float32 ulps expected).
TEST(GpuEmissionScale, JacobiAndProgressiveGiveTheSameAnswerScaled) {
    const test::RadiositySystem s = test::makeRadiositySystem("cornell_box.gltf", 150, 32);
    for (GpuSolver solver : {GpuSolver::jacobi, GpuSolver::progressive})
        for (bool f64 : {false, true}) {
            SolveOptions o;  // progressive: a coarser stop keeps the test short; scaling is what is checked
            if (solver == GpuSolver::progressive) o.tolerance = 1e-2;
            const SolveResult reference = solveOnGpu(solver, f64, s, s.problem, o);
            double maxB = 0.0;
            for (const auto& b : reference.radiosity) maxB = std::max({maxB, b.x, b.y, b.z});
            for (double scale : {1e-6, 1e6}) {
                RadiosityProblem p = s.problem;
                for (auto& e : p.emission) e *= scale;
                const SolveResult r = solveOnGpu(solver, f64, s, p, o);
                EXPECT_EQ(r.converged, reference.converged) << r.message;
                double worst = 0.0;
                for (size_t i = 0; i < r.radiosity.size(); ++i)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(r.radiosity[i][c] / scale - reference.radiosity[i][c]) / maxB);
                EXPECT_LT(worst, 1e-4) << r.solver << (f64 ? " double" : " float") << " x" << scale;
                std::printf("%s GPU %s emission x%g: max |B/s - B| = %.3g of max B, %u vs %u steps\n", r.solver.c_str(),
                            f64 ? "double" : "float", scale, worst, r.iterations, reference.iterations);
            }
        }
    EXPECT_EQ(context().validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
