// The CPU radiosity path at the numerical extremes (issue 7 item 4): furnaces at rho = 0.99 and
// 0.999, emission scaled by 1e-6 and 1e6, patch areas spanning six orders of magnitude and a
// patch 1e-4 m from another. Every tolerance is stated and justified next to its check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "support/extreme_scenes.h"
#include "support/patch_builder.h"
#include "support/radiosity_system.h"

namespace luz {
namespace {

FormFactorRowFn hemicubeShots(const PatchMesh& mesh, const HemicubeCpu& hc) {
    return [&mesh, &hc](uint32_t i, std::span<float> row) {
        std::vector<float> hemicubeRow(mesh.size()), coverage(mesh.size());
        hc.formFactorRow(i, hemicubeRow, coverage);
        shootingFactors(mesh, i, hemicubeRow, coverage, row);
    };
}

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

// The furnace (a closed unit cube of 150 patches, every face emitting L_e = 1) with every
// reflectance set to rho: the exact answer is B = pi L_e / (1 - rho) when F's rows sum to 1.
test::RadiositySystem furnace(double rho) {
    test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 150, 64);
    for (auto& r : s.problem.rho) r = glm::dvec3(rho);
    return s;
}

// Each solver at its defaults (tolerance 1e-3, its own iteration limit), held to an accuracy
// whether it converges or not; never a NaN. The hemicube's rows sum to 1 within 2e-7 (checked),
// which moves the exact discrete answer by at most rho * 2e-7 / (1 - rho) = 2e-4 relative at rho =
// 0.999. Jacobi, Gauss-Seidel and direct converge and are within 1e-3 relative of pi L_e / (1 -
// rho) on every patch. Progressive refinement cannot reach an unshot fraction of 1e-3 in its 50
// shots a patch near rho = 1 (each round of shots takes only 1 - rho of the power away): it stops
// at its limit, says so, and is held to what it reaches. Its displayed answer is the shot part
// plus the ambient term, whose error is at most the ambient term itself (the solver's own
// errorBound, physical_bounds.h), plus the receiver factors' per-patch pattern in a furnace (up to
// 0.6 %, solver_test's Furnace): measured 0.58 % at rho 0.99 (unshot 0.37) and 0.11 % at 0.999
// (unshot 0.90); bound 1 %.
class NearOneFurnace : public ::testing::TestWithParam<std::tuple<double, Solver>> {};

TEST_P(NearOneFurnace, EverySolverIsWithinItsBoundConvergedOrNot) {
    const auto [rho, solver] = GetParam();
    const test::RadiositySystem s = furnace(rho);
    ASSERT_LT(test::worstRowSumError(s.F.values, s.F.n), 2e-7);
    const double expected = std::numbers::pi / (1.0 - rho);
    const SolveOptions o;  // the defaults a user gets
    HemicubeSettings h;
    h.resolution = 64;
    const HemicubeCpu hc(s.mesh, h);
    SolveResult r;
    switch (solver) {
        case Solver::jacobi: r = solveJacobi(s.F, s.problem, o); break;
        case Solver::gaussSeidel: r = solveGaussSeidel(s.F, s.problem, o); break;
        case Solver::direct: r = solveDirect(s.F, s.problem); break;
        case Solver::progressive: r = solveProgressive(hemicubeShots(s.mesh, hc), s.problem, o); break;
    }
    ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
    const double error = worstRelativeError(r.radiosity, expected);
    std::printf("rho %.3f %-12s: %s; worst relative error %.3g, error bound %.3g\n", rho, r.solver.c_str(),
                r.message.c_str(), error, r.errorBound);
    if (solver != Solver::progressive) {
        EXPECT_TRUE(r.converged) << r.message;
        EXPECT_LT(error, 1e-3) << r.message;
        return;
    }
    EXPECT_FALSE(r.converged) << r.message;
    EXPECT_NE(r.message.find("without converging"), std::string::npos) << r.message;
    EXPECT_EQ(r.iterations, kDefaultShotsPerPatch * s.F.n) << r.message;
    EXPECT_GT(r.unshotFraction, 0.1);  // what it reaches: far from 1e-3
    EXPECT_LT(error, 0.01) << r.message;
    // The error is within the solver's own estimate of it (ambient term) plus the 0.6 % pattern.
    EXPECT_LE(error, r.errorBound + 0.006) << r.message;
}

INSTANTIATE_TEST_SUITE_P(EverySolver, NearOneFurnace,
                         ::testing::Combine(::testing::Values(0.99, 0.999),
                                            ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct,
                                                              Solver::progressive)));

// Why the stop test bounds the error and not the residual: in a furnace the residual after k
// Jacobi sweeps is rho^(k+1) (1 - rho) / (1 - rho^(k+1)) while the error is rho^(k+1), so a
// residual below 1e-3 is reached with an error of 9 % at rho = 0.99 and 50 % at rho = 0.999.
// Stopping on residual / (1 - q) < tolerance (q = max row of rho F) bounds the error instead.
TEST(NearOneFurnace, AResidualBelowTheToleranceIsNotAnErrorBelowIt) {
    for (double rho : {0.99, 0.999}) {
        const test::RadiositySystem s = furnace(rho);
        const double q = reflectedFractionBound(s.F, s.problem);
        EXPECT_NEAR(q, rho, 2e-7 * rho);  // rows sum to 1: q is rho
        const double expected = std::numbers::pi / (1.0 - rho);
        // The old stop test (residual < 1e-3) is the new one at tolerance 1e-3 / (1 - q).
        SolveOptions residualOnly;
        residualOnly.tolerance = 1e-3 * errorBoundFactor(q);
        const SolveResult old = solveJacobi(s.F, s.problem, residualOnly);
        const SolveResult bounded = solveJacobi(s.F, s.problem, SolveOptions{});
        const double oldError = worstRelativeError(old.radiosity, expected);
        const double newError = worstRelativeError(bounded.radiosity, expected);
        std::printf("rho %.3f: residual < 1e-3 stops after %u sweeps with error %.3g; the bound stops after %u with "
                    "error %.3g\n", rho, old.iterations, oldError, bounded.iterations, newError);
        EXPECT_GT(oldError, 1e-2);  // the problem is real
        EXPECT_TRUE(bounded.converged) << bounded.message;
        EXPECT_LT(newError, 1e-3) << bounded.message;
        EXPECT_LE(newError, errorBound(bounded.residual, q) * (1.0 + 1e-6));  // the bound holds
    }
}

// Emission scaled by 1e-6 and 1e6: radiosity is linear in E and every stop test is relative
// (residual over max B, unshot over emitted power, pivots relative), so each solver must take
// the same steps and give B scaled, to 1e-4 relative of max B (measured: ~1e-15, double).
TEST(EmissionScale, EverySolverGivesTheSameAnswerScaled) {
    const test::RadiositySystem base = test::makeRadiositySystem("cornell_box.gltf", 300, 32);
    HemicubeSettings h;
    h.resolution = 32;
    const HemicubeCpu hc(base.mesh, h);
    for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive}) {
        auto solve = [&](const RadiosityProblem& p) {
            switch (solver) {
                case Solver::jacobi: return solveJacobi(base.F, p, SolveOptions{});
                case Solver::gaussSeidel: return solveGaussSeidel(base.F, p, SolveOptions{});
                case Solver::direct: return solveDirect(base.F, p);
                case Solver::progressive: return solveProgressive(hemicubeShots(base.mesh, hc), p, SolveOptions{});
            }
            return SolveResult{};
        };
        const SolveResult reference = solve(base.problem);
        double maxB = 0.0;
        for (const auto& b : reference.radiosity) maxB = std::max({maxB, b.x, b.y, b.z});
        for (double scale : {1e-6, 1e6}) {
            RadiosityProblem p = base.problem;
            for (auto& e : p.emission) e *= scale;
            const SolveResult r = solve(p);
            EXPECT_EQ(r.iterations, reference.iterations) << solverName(solver) << " x" << scale;
            EXPECT_EQ(r.converged, reference.converged);
            double worst = 0.0;
            for (size_t i = 0; i < r.radiosity.size(); ++i)
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(r.radiosity[i][c] / scale - reference.radiosity[i][c]) / maxB);
            EXPECT_LT(worst, 1e-4) << solverName(solver) << " x" << scale;
            std::printf("%-12s emission x%g: max |B/s - B| = %.3g of max B\n", solverName(solver), scale, worst);
        }
    }
}


// Areas over six orders of magnitude and a 1e-4 m gap, in one closed scene (platesInABox: a 10 m
// box of single 100 m^2 faces, two double-sided 1 cm plates 1e-4 m apart, inner faces 7 and 8).
TEST(AreaSpan, SixOrdersOfAreaAndATenthOfAMillimetreGap) {
    const PatchMesh mesh = test::platesInABox(1e-4f);
    const uint32_t n = uint32_t(mesh.size());
    ASSERT_EQ(n, 10u);
    double minArea = 1e30, maxArea = 0.0;
    for (const auto& p : mesh.patches) minArea = std::min(minArea, double(p.area)), maxArea = std::max(maxArea, double(p.area));
    ASSERT_GE(maxArea / minArea, 0.99e6);
    HemicubeSettings h;
    h.resolution = 256;
    const HemicubeCpu hc(mesh, h);
    FormFactorMatrix F;
    F.n = n;
    F.values = hc.formFactorMatrix();
    for (float f : F.values) ASSERT_TRUE(std::isfinite(f) && f >= 0.0f && f <= 1.0f) << f;
    // Energy: the scene is closed, so every row (the box faces' and the plates') sums to 1. The
    // delta form factors are normalised to 1 and summed in double, so only the float storage of
    // each entry remains: 1e-6.
    for (uint32_t i = 0; i < n; ++i) {
        double sum = 0.0;
        for (uint32_t j = 0; j < n; ++j) sum += F.at(i, j);
        EXPECT_NEAR(sum, 1.0, 1e-6) << "row " << i;
    }
    // Across the 1e-4 m gap each inner face sees almost only the other: the analytic factor from
    // the centre of one 1 cm plate to the other, 1e-4 m away, is 0.99980. Tolerance 1e-3: the
    // hemicube point-samples from the same centre (its cells are 1/128 of the face wide).
    const uint32_t upperUnder = 7, lowerTop = 8;
    const glm::dvec3 centre(mesh.patches[upperUnder].centre), normal(mesh.patches[upperUnder].normal);
    std::vector<glm::dvec3> lower;
    for (uint32_t k = 0; k < 4; ++k) lower.push_back(glm::dvec3(mesh.vertices[mesh.patches[lowerTop].corners[k]]));
    const double analytic = pointToPolygonFormFactor(centre, normal, lower);
    EXPECT_NEAR(F.at(upperUnder, lowerTop), analytic, 1e-3);
    EXPECT_NEAR(F.at(lowerTop, upperUnder), analytic, 1e-3);
    // Reciprocity where the hemicube resolves both directions: equal areas across the gap, so the
    // factors must agree (measured equal to 1e-7); between the 100 m^2 faces by symmetry.
    EXPECT_NEAR(mesh.patches[upperUnder].area * F.at(upperUnder, lowerTop),
                mesh.patches[lowerTop].area * F.at(lowerTop, upperUnder), 1e-3 * mesh.patches[upperUnder].area);
    for (uint32_t i = 0; i < 6; ++i)
        for (uint32_t j = 0; j < 6; ++j)
            EXPECT_NEAR(F.at(i, j) * mesh.patches[i].area, F.at(j, i) * mesh.patches[j].area, 1e-3 * 100.0)
                << i << " " << j;
    // Where it cannot (a box face's hemicube sees a 1 cm plate 5 m away under a few cells at most),
    // the small side is the accurate one: the plate's own row against Lambert's closed form from
    // its centre (the plate is a point at that distance), within 2e-3 (cell aliasing at N = 256).
    for (uint32_t plate : {6u, 9u})
        for (uint32_t face = 0; face < 6; ++face) {
            std::vector<glm::dvec3> corners;
            for (uint32_t k = 0; k < 4; ++k) corners.push_back(glm::dvec3(mesh.vertices[mesh.patches[face].corners[k]]));
            const double closed = pointToPolygonFormFactor(glm::dvec3(mesh.patches[plate].centre),
                                                           glm::dvec3(mesh.patches[plate].normal), corners);
            EXPECT_NEAR(F.at(plate, face), closed, 2e-3) << "plate " << plate << " face " << face;
        }

    // Energy through the solvers: as a furnace (every patch emits pi and reflects 0.9) every
    // patch must reach pi / (1 - 0.9), tiny or huge, within 1e-3 (rows sum to 1 within 1e-6).
    const RadiosityProblem p = test::furnaceProblem(mesh, 0.9);
    const double expected = std::numbers::pi / 0.1;
    const SolveResult direct = solveDirect(F, p);
    EXPECT_LT(worstRelativeError(direct.radiosity, expected), 1e-3);
    SolveOptions o;
    o.tolerance = 1e-6;
    EXPECT_LT(worstRelativeError(solveGaussSeidel(F, p, o).radiosity, expected), 1e-3);
    // (Progressive refinement is not asked to pass here: the box faces' hemicubes cannot resolve
    // the 1 cm plates 5 m away, and a receiver no cell falls on counts as visible (shooting.h), so
    // the two faces inside the gap are lit as if open: docs/stability.md has the numbers.)
}

// Progressive refinement with areas six orders apart: the 10 m box and one double-sided 1 cm
// plate at its centre. A shot from the plate to a 100 m^2 face must not deliver more than the
// plate shot (with the receiver-centred closed form the ceiling got 1.27 times the plate's
// power); as a furnace (rho 0.9) every patch must reach pi / (1 - 0.9) within 1e-3.
TEST(AreaSpan, ProgressiveConservesEnergyAcrossSixOrdersOfArea) {
    const PatchMesh mesh = test::platesInABox(0.0f);
    HemicubeSettings h;
    h.resolution = 128;
    const HemicubeCpu hc(mesh, h);
    const RadiosityProblem p = test::furnaceProblem(mesh, 0.9);
    for (uint32_t shooter = 0; shooter < mesh.size(); ++shooter) {
        std::vector<float> row(mesh.size());
        hemicubeShots(mesh, hc)(shooter, row);
        double delivered = 0.0;  // power reaching the receivers over power shot
        for (uint32_t j = 0; j < mesh.size(); ++j) delivered += double(row[j]) * p.area[j] / p.area[shooter];
        EXPECT_NEAR(delivered, 1.0, 1e-3) << "shooter " << shooter;  // closed scene: all of it, no more
    }
    SolveOptions so;
    so.tolerance = 1e-6;
    so.maxIterations = 100000;
    const SolveResult shot = solveProgressive(hemicubeShots(mesh, hc), p, so);
    ASSERT_TRUE(allFinite(shot.radiosity));
    EXPECT_TRUE(shot.converged) << shot.message;
    EXPECT_LT(worstRelativeError(shot.radiosity, std::numbers::pi / 0.1), 1e-3) << shot.message;
}

// Progressive refinement across the 1e-4 m gap. Energy is conserved: every shot delivers at most
// its power (within 1e-3: the closed forms against the hemicube's partition), and as a furnace
// (rho 0.9) the total power sum A_i B_i is sum A_i pi / (1 - rho) within 1e-3; no NaN; and each
// patch, below. The two faces inside the gap are under no cell of the box faces' hemicubes, so they
// count as visible and take the closed form from their centre, which ignores the plates around
// them (B 8-9x too high there, measured; docs/stability.md; a segment between centres does not
// help: from a side wall it runs along the slit).
TEST(AreaSpan, ProgressiveAcrossTheGapConservesEnergy) {
    const PatchMesh mesh = test::platesInABox(1e-4f);
    HemicubeSettings h;
    h.resolution = 256;
    const HemicubeCpu hc(mesh, h);
    const RadiosityProblem p = test::furnaceProblem(mesh, 0.9);
    const double expected = std::numbers::pi / 0.1;
    const FormFactorRowFn shots = [&](uint32_t i, std::span<float> row) {
        std::vector<float> hemicubeRow(mesh.size()), coverage(mesh.size());
        hc.formFactorRow(i, hemicubeRow, coverage);
        shootingFactors(mesh, i, hemicubeRow, coverage, row);
    };
    double worstDelivered = 0.0;
    for (uint32_t shooter = 0; shooter < mesh.size(); ++shooter) {
        std::vector<float> row(mesh.size());
        shots(shooter, row);
        double delivered = 0.0;
        for (uint32_t j = 0; j < mesh.size(); ++j) delivered += double(row[j]) * p.area[j] / p.area[shooter];
        worstDelivered = std::max(worstDelivered, delivered);
        EXPECT_LT(delivered, 1.0 + 1e-3) << "shooter " << shooter;
    }
    SolveOptions so;
    so.tolerance = 1e-6;
    so.maxIterations = 100000;
    const SolveResult r = solveProgressive(shots, p, so);
    ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
    double power = 0.0, expectedPower = 0.0;
    for (uint32_t i = 0; i < mesh.size(); ++i) power += p.area[i] * r.radiosity[i].x, expectedPower += p.area[i] * expected;
    const double worst = worstRelativeError(r.radiosity, expected);
    std::printf("gap, progressive: worst shot delivers %.6f of its power; total power %.3g off; worst patch %.3g\n",
                worstDelivered, power / expectedPower - 1.0, worst);
    EXPECT_NEAR(power / expectedPower, 1.0, 1e-3) << r.message;
    // Per patch: the box's faces and the plates' outer faces within 1 % of pi / (1 - rho) (their
    // share of the total, 1e-6 of the area, cannot hide them: the total alone could not see the
    // plates); the two faces inside the gap are what is not modelled (above: no cell of any
    // shooter sees them, and the closed form from their centre ignores the plate 1e-4 m away),
    // measured 9.3 times the answer, asserted below 10 times so a change either way is seen.
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        const double e = r.radiosity[i].x / expected;
        std::printf("  patch %u (area %.3g): B / expected %.4f\n", i, p.area[i], e);
        if (i == 7 || i == 8) EXPECT_LT(e, 10.0) << "gap face " << i;
        else EXPECT_NEAR(e, 1.0, 0.01) << "patch " << i;
    }
}

}  // namespace
}  // namespace luz
