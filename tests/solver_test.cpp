// Radiosity solvers against physics: furnaces (B = E / (1 - rho) = pi L_e / (1 - rho)), agreement
// of the four solvers, monotone unshot power in progressive refinement, honest non-convergence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "scene/gltf_loader.h"
#include "core/error.h"
#include "support/agreement.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"

namespace luz {
namespace {

using SceneSystem = test::RadiositySystem;
SceneSystem makeSystem(const std::string& sceneName, uint32_t maxPatches, uint32_t hemicube) {
    return test::makeRadiositySystem(sceneName, maxPatches, hemicube);
}

// Progressive refinement as luz runs it: one hemicube at the shooter, receiver factors from it.
FormFactorRowFn hemicubeShots(const PatchMesh& mesh, const HemicubeCpu& hc) {
    return [&mesh, &hc](uint32_t i, std::span<float> row) {
        std::vector<float> hemicubeRow(mesh.size()), coverage(mesh.size());
        hc.formFactorRow(i, hemicubeRow, coverage);
        shootingFactors(mesh, i, hemicubeRow, coverage, row);
    };
}

// Shots that deliver exactly the gathering matrix's column: progressive then solves the very
// system the other solvers solve.
FormFactorRowFn matrixShots(const FormFactorMatrix& F) {
    return [&F](uint32_t i, std::span<float> row) {
        for (uint32_t j = 0; j < F.n; ++j) row[j] = F.at(j, i);
    };
}

double maxB(const std::vector<glm::dvec3>& B) {
    double m = 0.0;
    for (const auto& b : B) m = std::max({m, b.x, b.y, b.z});
    return m;
}

// Furnace: a closed cube, every face emitting L_e = 1 and reflecting rho. Exactly
// B = pi L_e / (1 - rho) everywhere when each row of F sums to 1. Tolerance 0.5 % (the issue's):
// the solver tolerance is set so the iteration error e <= r / (1 - rho) is far below it
// (1e-7 / (1 - 0.99) = 1e-5), leaving the hemicube's row-sum error as the only real source.
class Furnace : public ::testing::TestWithParam<std::tuple<const char*, double, Solver>> {};

TEST_P(Furnace, EveryPatchReachesPiLeOverOneMinusRho) {
    const auto [name, rho, solver] = GetParam();
    const SceneSystem s = makeSystem(name, 150, 64);
    const double expected = std::numbers::pi * 1.0 / (1.0 - rho);
    SolveOptions o;
    o.tolerance = 1e-7;
    o.maxIterations = 200000;
    SolveResult r;
    switch (solver) {
        case Solver::jacobi: r = solveJacobi(s.F, s.problem, o); break;
        case Solver::gaussSeidel: r = solveGaussSeidel(s.F, s.problem, o); break;
        case Solver::direct: r = solveDirect(s.F, s.problem); break;
        case Solver::progressive: {
            HemicubeSettings h;
            h.resolution = 64;
            const HemicubeCpu hc(s.mesh, h);
            // Unshot fraction 1e-5: the ambient term covers what is left, uniformly in a furnace.
            o.tolerance = 1e-5;
            o.maxIterations = 2000000;
            r = solveProgressive(hemicubeShots(s.mesh, hc), s.problem, o);
            break;
        }
    }
    EXPECT_TRUE(r.converged) << r.message;
    // Progressive refinement's shots deliver exactly what the shooter's hemicube sees
    // (radiosity/solve/shooting/shooting.h): the total is exact, and per patch the receiver factors' view leaves
    // a zero-mean pattern (measured 0.45 %, 0.50 %, 0.58 % at rho 0.5, 0.9, 0.99): 1 % there.
    const double tolerance = solver == Solver::progressive ? 0.01 : 0.005;
    for (size_t i = 0; i < r.radiosity.size(); ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(r.radiosity[i][c], expected, tolerance * expected) << name << " patch " << i << " " << r.message;
}

INSTANTIATE_TEST_SUITE_P(
    AllSolvers, Furnace,
    ::testing::Combine(::testing::Values("furnace_50.gltf"), ::testing::Values(0.5),
                       ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive)));
INSTANTIATE_TEST_SUITE_P(
    Rho90, Furnace,
    ::testing::Combine(::testing::Values("furnace_90.gltf"), ::testing::Values(0.9),
                       ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive)));
INSTANTIATE_TEST_SUITE_P(
    Rho99, Furnace,
    ::testing::Combine(::testing::Values("furnace_99.gltf"), ::testing::Values(0.99),
                       ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive)));

// The four solvers on the Cornell box at a size where the direct solver runs, on one matrix,
// compared per patch and channel relative to the patch's own B (support/agreement.h; the floor for
// near-black channels is 1 % of a typical surface). The iterative ones stop at 1e-8 (residual /
// (1 - q) for Jacobi and Gauss-Seidel, unshot fraction for progressive): errors of ~1e-8 of max B,
// at most ~1e-6 of the darkest patch's B; the tolerance 1e-4 is set from the measured 2e-6 with
// room for other compilers' rounding, and sits far below the change a 1 % loss or gain of indirect
// light makes on any surface (at least 2.6e-3 of a patch's B here: the mutation check below).
TEST(Solvers, FourSolversAgreeOnTheCornellBox) {
    const SceneSystem s = makeSystem("cornell_box.gltf", 400, 64);
    SolveOptions o;
    o.tolerance = 1e-8;
    o.maxIterations = 1000000;
    const SolveResult direct = solveDirect(s.F, s.problem);
    const SolveResult jacobi = solveJacobi(s.F, s.problem, o);
    const SolveResult gs = solveGaussSeidel(s.F, s.problem, o);
    const SolveResult prog = solveProgressive(matrixShots(s.F), s.problem, o);
    ASSERT_TRUE(jacobi.converged && gs.converged && prog.converged);
    const double floor = test::nearBlackFloor(direct.radiosity, s.problem);
    ASSERT_GT(floor, 0.0);
    constexpr double kTolerance = 1e-4;
    for (const SolveResult* r : {&jacobi, &gs, &prog}) {
        const test::Disagreement d = test::relativeDisagreement(r->radiosity, direct.radiosity, floor);
        std::printf("%s vs direct: %.3g of the patch's B (patch %zu)\n", r->solver.c_str(), d.worst, d.patch);
        EXPECT_LT(d.worst, kTolerance) << r->solver << " patch " << d.patch << " channel " << d.channel;
    }
    // The mutation check: 1 % more (or less) indirect light on any one surface that does not emit
    // and is at least 1 % of the area fails this comparison.
    double totalArea = 0.0;
    std::vector<double> surfaceArea(s.mesh.surfaceCount, 0.0);
    std::vector<uint8_t> emits(s.mesh.surfaceCount, 0);
    for (size_t i = 0; i < s.mesh.size(); ++i) {
        surfaceArea[s.mesh.patches[i].surface] += s.mesh.patches[i].area, totalArea += s.mesh.patches[i].area;
        if (s.problem.emission[i] != glm::dvec3(0.0)) emits[s.mesh.patches[i].surface] = 1;
    }
    size_t surfaces = 0;
    double smallest = INFINITY;
    for (uint32_t k = 0; k < s.mesh.surfaceCount; ++k) {
        if (emits[k] || surfaceArea[k] < 0.01 * totalArea) continue;
        for (double change : {0.01, -0.01}) {
            const auto mutated = test::withIndirectChanged(direct.radiosity, s.problem, s.F, s.mesh, k, change);
            const double d = test::relativeDisagreement(mutated, direct.radiosity, floor).worst;
            smallest = std::min(smallest, d);
            EXPECT_GT(d, kTolerance) << "surface " << k << " indirect x" << 1 + change;
        }
        ++surfaces;
    }
    EXPECT_GE(surfaces, 5u);  // walls, floor, ceiling and the blocks' sides
    std::printf("a 1 %% change of indirect light moves some patch of each of %zu surfaces by at least %.3g\n",
                surfaces, smallest);
    // Gauss-Seidel needs no more sweeps than Jacobi on this diagonally dominant system.
    EXPECT_LE(gs.iterations, jacobi.iterations);
    EXPECT_LT(direct.residual, 1e-9);
}

// Progressive refinement as luz runs it (one hemicube at the shooter, receiver factors from it,
// shooting.h) is a different discretisation of the same integral than the gathering matrix: the
// receiver's closed form times the shooter's visibility, each shot scaled to what the shooter's
// hemicube sees. Per patch the two differ most on the small pieces cut against the blocks' bases
// (near-field visibility sampled differently: many times those patches' own B); on the surfaces'
// means (channels summed) they differ by up to 6.4 % (measured, the default mesh at hemicube 64,
// a block's small side face; most surfaces within 2 %): the bound is 8 %. This comparison cannot see a 1 % change of indirect light; the anchor to the path-traced
// reference (anchor_test.cpp) and the matrix solvers' agreement above can.
TEST(Solvers, ShotsAsLuzRunsThemAgreeWithTheMatrixOnEverySurface) {
    const SceneSystem s = makeSystem("cornell_box.gltf", 400, 64);
    SolveOptions o;
    o.tolerance = 1e-7;
    o.maxIterations = 1000000;
    const SolveResult direct = solveDirect(s.F, s.problem);
    HemicubeSettings h;
    h.resolution = 64;
    const HemicubeCpu hc(s.mesh, h);
    const SolveResult shots = solveProgressive(hemicubeShots(s.mesh, hc), s.problem, o);
    ASSERT_TRUE(shots.converged) << shots.message;
    auto surfaceMeans = [&](const std::vector<glm::dvec3>& B) {
        std::vector<glm::dvec3> mean(s.mesh.surfaceCount, glm::dvec3(0.0));
        std::vector<double> area(s.mesh.surfaceCount, 0.0);
        for (size_t i = 0; i < s.mesh.size(); ++i) {
            mean[s.mesh.patches[i].surface] += B[i] * double(s.mesh.patches[i].area);
            area[s.mesh.patches[i].surface] += s.mesh.patches[i].area;
        }
        for (size_t k = 0; k < mean.size(); ++k) mean[k] /= std::max(area[k], 1e-30);
        return mean;
    };
    // Each surface's light summed over the channels (a dark channel of a coloured wall, a few
    // 1e-3 of the light, differs most and means least).
    auto summed = [](std::vector<glm::dvec3> v) {
        for (auto& b : v) b = glm::dvec3(b.x + b.y + b.z);
        return v;
    };
    const auto ref = summed(surfaceMeans(direct.radiosity)), got = summed(surfaceMeans(shots.radiosity));
    const test::Disagreement d = test::relativeDisagreement(got, ref, 0.0);
    std::printf("shots vs the matrix, surface means: %.3g (surface %zu: %.4g against %.4g)\n", d.worst, d.patch,
                got[d.patch][d.channel], ref[d.patch][d.channel]);
    EXPECT_LT(d.worst, 0.08) << "surface " << d.patch;
    const test::Disagreement patches =
        test::relativeDisagreement(shots.radiosity, direct.radiosity, test::nearBlackFloor(direct.radiosity, s.problem));
    std::printf("shots vs the matrix, per patch: %.3g (patch %zu, area %.3g)\n", patches.worst, patches.patch,
                s.mesh.patches[patches.patch].area);
}

TEST(Solvers, UnshotPowerNeverIncreases) {
    const SceneSystem s = makeSystem("cornell_box.gltf", 300, 32);
    HemicubeSettings h;
    h.resolution = 32;
    const HemicubeCpu hc(s.mesh, h);
    SolveOptions o;
    o.tolerance = 1e-4;
    const SolveResult r = solveProgressive(hemicubeShots(s.mesh, hc), s.problem, o);
    ASSERT_GT(r.history.size(), 10u);
    for (size_t k = 1; k < r.history.size(); ++k)
        ASSERT_LE(r.history[k], r.history[k - 1] * (1.0 + 1e-12)) << "shot " << k;
}

TEST(Solvers, SaysWhenItStopsWithoutConverging) {
    const SceneSystem s = makeSystem("furnace_99.gltf", 60, 32);
    SolveOptions o;
    o.tolerance = 1e-9;
    o.maxIterations = 5;
    const SolveResult j = solveJacobi(s.F, s.problem, o);
    EXPECT_FALSE(j.converged);
    EXPECT_EQ(j.iterations, 5u);
    EXPECT_NE(j.message.find("without converging"), std::string::npos) << j.message;
    const SolveResult g = solveGaussSeidel(s.F, s.problem, o);
    EXPECT_FALSE(g.converged);
    EXPECT_NE(g.message.find("without converging"), std::string::npos);
    for (const auto& b : j.radiosity) EXPECT_TRUE(std::isfinite(b.x));
}

TEST(Solvers, JacobiResidualMatchesTheDefinition) {
    const SceneSystem s = makeSystem("cornell_box.gltf", 200, 32);
    SolveOptions o;
    o.tolerance = 1e-4;
    const SolveResult j = solveJacobi(s.F, s.problem, o);
    EXPECT_NEAR(j.residual, residual(s.F, s.problem, j.radiosity), 1e-12);
    EXPECT_LT(j.residual, 1e-4);
}

TEST(Solvers, DirectRefusesAboveItsStatedSize) {
    FormFactorMatrix F;
    F.n = kDirectSolverMaxPatches + 1;
    RadiosityProblem p;
    try {
        solveDirect(F, p);
        FAIL() << "expected a refusal";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(std::to_string(kDirectSolverMaxPatches)), std::string::npos) << e.what();
    }
}

TEST(Solvers, MatrixBudgetIsRespected) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, m);
    RadiositySettings settings;
    settings.solver = Solver::jacobi;
    settings.hemicube = 16;
    settings.matrixBudgetBytes = 1024;  // far too small for any F
    try {
        solveRadiosityCpu(scene, mesh, settings);
        FAIL() << "expected a refusal";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("progressive"), std::string::npos) << e.what();
    }
    settings.solver = Solver::progressive;  // O(N) memory: runs under the same budget
    EXPECT_NO_THROW(solveRadiosityCpu(scene, mesh, settings));
}

}  // namespace
}  // namespace luz
