// Extended form factors (radiosity/form_factors/specular_paths.h; Wallace, Cohen & Greenberg 1987, Sillion &
// Puech 1989): hemicube cells that see a mirror continue through it, so light reflected by ideal
// specular surfaces reaches the radiosity. Physics checked: the mirror furnace (a closed cube with
// one lossless mirror wall is, seen from its diffuse walls, a closed 1 x 1 x 2 box: B = E / (1 -
// rho) everywhere), row sums (1 in a closed box; k_r = 0.5 absorbs half of what meets the mirror),
// the mirror-image form factor and reciprocity.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "render/output/exr_io.h"
#include "scene/materials.h"
#include "support/mirror_box.h"
#include "support/polished_plates.h"
#include "support/test_support.h"

namespace luz {
namespace {

double rowSum(const std::vector<float>& row) {
    double s = 0.0;
    for (float f : row) s += double(f);
    return s;
}

// The furnace: walls E = 1, rho = 0.5, the z = 0 wall a lossless mirror. With extended
// rows every diffuse row sums to 1 (nothing escapes a closed box, the mirror loses nothing), so
// B = 2 solves the system exactly whatever the resolution: the 1 % is the solvers' tolerance and
// progressive refinement's reciprocal shots (shooting.h). The plain hemicube (the mirror absorbs)
// read 1.64 to 1.83.
class MirrorFurnace : public ::testing::TestWithParam<Solver> {};

// A furnace box solved at hemicube 64 to a tolerance of 1e-5.
RadiositySolution solveFurnace(const test::MirrorBox& box, Solver solver) {
    RadiositySettings settings;
    settings.solver = solver;
    settings.hemicube = 64;
    settings.solve.tolerance = 1e-5;
    return solveRadiosityCpu(box.scene, box.mesh, settings);
}

TEST_P(MirrorFurnace, EveryDiffuseWallReadsEOverOneMinusRho) {
    const test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f);
    const RadiositySolution s = solveFurnace(box, GetParam());
    ASSERT_TRUE(s.result.converged) << s.result.message;
    double lo = 1e9, hi = 0.0;
    for (uint32_t i = 0; i < box.mesh.size(); ++i) {
        if (box.mirror(i)) continue;
        for (int c = 0; c < 3; ++c) {
            lo = std::min(lo, s.result.radiosity[i][c]);
            hi = std::max(hi, s.result.radiosity[i][c]);
        }
    }
    std::printf("%s: diffuse walls read %.5f .. %.5f\n", solverName(GetParam()), lo, hi);
    EXPECT_NEAR(lo, 2.0, 0.02);
    EXPECT_NEAR(hi, 2.0, 0.02);
}

// Every solver, named for gtest (no dash).
const auto kEverySolver = ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive);
std::string solverParamName(const ::testing::TestParamInfo<Solver>& info) {
    return info.param == Solver::gaussSeidel ? "gauss_seidel" : solverName(info.param);
}

INSTANTIATE_TEST_SUITE_P(Solvers, MirrorFurnace, kEverySolver, solverParamName);

// A wall that is half mirror, half diffuse (metallic 0.5, base colour 0.5, roughness 0: k_r = 0.25,
// rho = 0.25), in a closed box whose other walls reflect 0.5 diffusely, every wall emitting 1.
// Every surface returns half of what reaches it, so the light field is uniform: the diffuse walls'
// irradiance is 2 (B = 1 + 0.5 x 2 = 2, the mirror image of the box included) and the half
// mirror's own radiosity (its diffuse part) 1 + 0.25 x 2 = 1.5. Its cells count once for it and
// its reflection goes on; a cell counted twice (once as the patch's, once as the walk's first
// landing) read the diffuse walls up to 2.25 and the half mirror itself 1.5 (it sees none of
// itself).
class HalfMirrorFurnace : public ::testing::TestWithParam<Solver> {};

TEST_P(HalfMirrorFurnace, EveryWallReadsItsUniformFieldValue) {
    test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f);
    test::makeHalfMirrors(box);
    ASSERT_NEAR(box.scene.materials[1].metalReflectance.x, 0.25f, 1e-6f);
    ASSERT_NEAR(box.scene.materials[1].rho.x, 0.25f, 1e-6f);
    const RadiositySolution s = solveFurnace(box, GetParam());
    ASSERT_TRUE(s.result.converged) << s.result.message;
    double lo = 1e9, hi = 0.0, mirrorLo = 1e9, mirrorHi = 0.0;
    for (uint32_t i = 0; i < box.mesh.size(); ++i) {
        const double b = s.result.radiosity[i].x;
        if (box.mirror(i)) mirrorLo = std::min(mirrorLo, b), mirrorHi = std::max(mirrorHi, b);
        else lo = std::min(lo, b), hi = std::max(hi, b);
    }
    std::printf("%s: diffuse walls %.5f .. %.5f, the half mirror %.5f .. %.5f\n", solverName(GetParam()), lo, hi,
                mirrorLo, mirrorHi);
    EXPECT_NEAR(lo, 2.0, 0.02);
    EXPECT_NEAR(hi, 2.0, 0.02);
    EXPECT_NEAR(mirrorLo, 1.5, 0.015);
    EXPECT_NEAR(mirrorHi, 1.5, 0.015);
}

INSTANTIATE_TEST_SUITE_P(Solvers, HalfMirrorFurnace, kEverySolver, solverParamName);

// Two polished metallic-0.85 plates 2 cm apart (test::facingPlates: k_r 0.85, rho 0.15, each
// emitting 1): each patch sees the facing one, and in it itself and the facing one again and
// again, so its extended factor to the facing patch is about 3 (0.9 / (1 - 0.85^2)). Progressive
// refinement's shots give the specular part by reciprocity, capped at the row bound
// (extendedRowBound, 6.6 here): with the cap of 1 that plain and pure-mirror factors take, its B
// read 0.20 of Jacobi's (1.58 for 7.89); now within 1 % of it (measured 0.18 %).
TEST(ExtendedRows, ProgressiveShotsBetweenFacingHalfMirrorsAgreeWithJacobi) {
    const test::MirrorBox plates = test::facingPlates(2, 0.02f, 0.85f);
    RadiositySettings settings;
    settings.hemicube = 32;
    settings.specular.maxDepth = 64;
    settings.solve.tolerance = 1e-5;
    settings.solve.maxIterations = 20000;  // 8 patches that pass light back and forth: more than 50 shots each
    settings.solver = Solver::jacobi;
    const RadiositySolution jacobi = solveRadiosityCpu(plates.scene, plates.mesh, settings);
    settings.solver = Solver::progressive;
    const RadiositySolution progressive = solveRadiosityCpu(plates.scene, plates.mesh, settings);
    ASSERT_TRUE(jacobi.result.converged) << jacobi.result.message;
    ASSERT_TRUE(progressive.result.converged) << progressive.result.message;
    double worst = 0.0;
    for (size_t i = 0; i < plates.mesh.size(); ++i)
        worst = std::max(worst, std::abs(progressive.result.radiosity[i].x / jacobi.result.radiosity[i].x - 1.0));
    std::printf("facing half mirrors: B %.4f (Jacobi) and %.4f (progressive), worst ratio %.4f off 1\n",
                jacobi.result.radiosity[0].x, progressive.result.radiosity[0].x, worst);
    EXPECT_GT(jacobi.result.radiosity[0].x, 5.0) << "the plates must pass light back and forth";
    EXPECT_LT(worst, 0.01);
}

// Polished half-metal plates 2 cm apart (metallic 0.45, base colour 1: rho 0.55 + k_r 0.45, lossless
// but at their edges), at luz's defaults: B is near 50 times E, far above the plain bound E / (1 -
// rho_max) = 2.2, which `luz render` took for a bug in the solve and refused the scene with every
// solver. The bound with what such surfaces pass on (physical_bounds.h: rho_max times the rows'
// bound, 0.99 here) holds it. Three places took such rows for at most 1, and each is now checked:
// - progressive refinement stops at its shot limit (50 a patch) with a fifth of the light unshot;
//   its ambient term read 0.80 of the answer while a shot's landing fraction was clamped to 1 (the
//   plates land 1.78 of each shot, ambient.h);
// - the element matrix of Jacobi and Gauss-Seidel over elements scaled every row to at most 1
//   (elementMatrix): the plates read 2.2;
// - the bound itself.
// Elements: each patch's mean against a converged progressive solve over elements.
TEST(ExtendedRows, PolishedPlatesStayWithinTheirBoundAndTheAmbientCarriesWhatTheyPass) {
    const test::MirrorBox plates = test::polishedPlates();
    test::forPolishedPlatesCases(plates, [&](RadiositySettings settings, const RadiositySolution& exact) {
        double maxB = 0.0;
        for (const glm::dvec3& b : exact.result.radiosity) maxB = std::max(maxB, b.x);
        const RadiosityBound plain = radiosityBound(RadiosityProblem::fromScene(plates.scene, plates.mesh));
        std::printf("polished plates, threshold %.1f: max B %.3f; plain bound %.3f, with what they pass on %.3f (%s)\n",
                    settings.elements.subdivision.threshold, maxB, plain.limit, exact.bound.limit, exact.bound.why.c_str());
        EXPECT_GT(maxB, 10.0 * plain.limit) << "the plates must pass the plain bound by far";
        EXPECT_LT(maxB, exact.bound.limit);
        EXPECT_LT(exact.bound.limit, 200.0) << "the bound must stay finite and near the answer";
        for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::progressive}) {
            SCOPED_TRACE(solverName(solver));
            settings.solver = solver;
            const RadiositySolution r = solveRadiosityCpu(plates.scene, plates.mesh, settings);
            EXPECT_LT(test::polishedPlatesDeviation(plates, r, exact), 0.01);
        }
    });
}

// Row sums of the extended rows: 1 in the closed box with a lossless mirror (up to float sums:
// 1e-4); with k_r = 0.5 the row loses half of what the plain hemicube sends to the mirror,
// 1 - 0.5 F_i,mirror (a plane mirror in a convex box is met at most once per path).
TEST(ExtendedRows, RowSumsCountWhatTheMirrorAbsorbs) {
    for (float kr : {1.0f, 0.5f}) {
        SCOPED_TRACE(kr);
        const test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, kr);
        HemicubeSettings settings;
        settings.resolution = 64;
        const HemicubeCpu plain(box.mesh, settings);
        const HemicubeCpu extended(box.mesh, settings, makeSpecularPaths(box.scene, box.mesh, {}));
        ASSERT_NE(extended.specularPaths(), nullptr);
        const size_t n = box.mesh.size();
        std::vector<float> a(n), b(n), cover(n), through(n);
        double worst = 0.0;
        for (uint32_t i = 0; i < n; ++i) {
            if (box.mirror(i)) continue;
            plain.formFactorRow(i, a);
            double toMirror = 0.0;
            for (uint32_t j = 0; j < n; ++j)
                if (box.mirror(j)) toMirror += a[j];
            ExtendedRowParts parts{through};
            extended.formFactorRow(i, b, cover, parts);
            const double expected = 1.0 - (1.0 - double(kr)) * toMirror;
            worst = std::max(worst, std::abs(rowSum(b) - expected));
            for (uint32_t j = 0; j < n; ++j)
                if (box.mirror(j)) ASSERT_EQ(b[j], 0.0f) << "a pure mirror holds no radiosity of its own";
            // What the surfaces see: all of the box but what the mirror absorbed (no sky).
            EXPECT_NEAR(parts.surfaceView, 1.0, 1e-4);
        }
        EXPECT_LE(worst, 1e-4);
    }
}

void checkMirrorImageRows(const SpecularPathOptions& options, double scale) {
    const test::MirrorBox box = test::mirrorBox(4, 0.5f, 1.0f, 1.0f);
    HemicubeSettings settings;
    settings.resolution = 128;
    const HemicubeCpu extended(box.mesh, settings, makeSpecularPaths(box.scene, box.mesh, options));
    const size_t n = box.mesh.size();
    std::vector<std::vector<float>> through(n, std::vector<float>(n));
    std::vector<std::vector<double>> analytic(n, std::vector<double>(n, 0.0));
    std::vector<float> row(n), cover(n);
    for (uint32_t i = 0; i < n; ++i) {
        if (box.mirror(i)) continue;
        ExtendedRowParts parts{through[i]};
        extended.formFactorRow(i, row, cover, parts);
        const Patch& p = box.mesh.patches[i];
        for (uint32_t j = 0; j < n; ++j) {
            if (box.mirror(j)) continue;
            const Patch& q = box.mesh.patches[j];
            std::array<glm::dvec3, 4> image;
            for (uint32_t c = 0; c < q.cornerCount; ++c) {
                const glm::dvec3 v(box.mesh.vertices[q.corners[c]]);
                image[c] = glm::dvec3(v.x, v.y, -v.z);  // reflected in z = 0
            }
            analytic[i][j] = pointToPolygonFormFactor(glm::dvec3(p.centre), glm::dvec3(p.normal),
                                                      std::span(image.data(), q.cornerCount));
        }
    }
    double worstPair = 0.0, worstRow = 0.0, worstReciprocity = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        if (box.mirror(i)) continue;
        double rowAnalytic = 0.0, rowMeasured = 0.0;
        for (uint32_t j = 0; j < n; ++j) {
            if (box.mirror(j)) continue;
            rowAnalytic += analytic[i][j];
            rowMeasured += through[i][j];
            if (analytic[i][j] > 0.01) worstPair = std::max(worstPair, std::abs(through[i][j] / analytic[i][j] - 1.0));
            const double Ai = box.mesh.patches[i].area, Aj = box.mesh.patches[j].area;
            const double ij = Ai * through[i][j], ji = Aj * through[j][i];
            const double allowed = 0.05 * scale * (ij + ji) + std::abs(Ai * analytic[i][j] - Aj * analytic[j][i]);
            if (analytic[i][j] > 0.01) worstReciprocity = std::max(worstReciprocity, std::abs(ij - ji) / allowed);
        }
        if (rowAnalytic > 0.0) worstRow = std::max(worstRow, std::abs(rowMeasured / rowAnalytic - 1.0));
    }
    std::printf("mirror image, %g x %g cells a ray: worst pair %.4f, worst row %.4f, worst reciprocity %.3f of its allowance\n", scale, scale, worstPair,
                worstRow, worstReciprocity);
    EXPECT_LE(worstPair, 0.05 * scale);
    EXPECT_LE(worstRow, 0.01 * scale);
    EXPECT_LE(worstReciprocity, 1.0);
}

// The extended part of F_ij through the plane mirror z = 0 is the form factor from i's centre to
// j's mirror image (Wallace, Cohen & Greenberg 1987's mirror-image hemicube), the closed form here.
// Tolerance: a hemicube factor point-samples j's image with cells of 2/N across, so its error
// is about the cells on the image's outline against those inside it; at N = 128 a receiver of a
// 4 x 4 wall seen from 1 to 2 m covers 200 to 1 000 cells, its outline some 50 to 120: 5 % for
// one pair (measured 3.2 %), and a row's total within 1 % (outline errors cancel across
// neighbours; measured 0.9 %).
// Reciprocity A_i F_ij = A_j F_ji: the hemicube measures from each patch's centre, and the
// point-to-patch closed form is itself not reciprocal for near pairs (23 % between neighbours by
// the mirror's edge), so the test allows that asymmetry of the closed forms plus the two rows'
// hemicube errors (5 % each).
// With blocks of B x B specular cells per ray (the default B = 2) the image is sampled with cells
// B times as wide, so its outline error, and each tolerance, is B times as large.
TEST(ExtendedRows, MirrorPartIsTheImageFormFactorAndReciprocal) {
    for (const uint32_t block : {1u, SpecularPathOptions{}.blockCells}) {
        SCOPED_TRACE(block);
        SpecularPathOptions options;
        options.blockCells = block;
        checkMirrorImageRows(options, double(block));
    }
}

// A lossless glass slab (transmission 1, ior 1.5, clear; 2 x 60 x 60 cm, closed, its faces facing
// out) floating in the closed furnace: at each crossing Fresnel reflection and transmission add to
// 1 (and total internal reflection keeps all), so the diffuse walls again read E / (1 - rho) = 2
// with the gathering solvers and with progressive shots, whose reciprocity holds for a path that
// enters and leaves the glass (one interface alone scales it by n^2: a closed slab, not a sheet).
// The 1 %: what --min-weight 0.01 cuts (rows lose at most 0.1 %). --max-depth is the deepest
// (64): light entering the slab's 2 cm edge from the ceiling is trapped by total internal
// reflection along its 60 cm and bounces dozens of times, so the default 5 bounces lose up to 3.5 %
// of such a row (1.957 on the wall above the slab) -- the cut the ray pass makes, by design.
TEST(ExtendedRows, GlassSlabFurnaceReadsEOverOneMinusRho) {
    test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f, {});
    box.scene.materials.push_back(mapMaterial(test::clearGlass()));
    const size_t before = box.mesh.size();
    test::addSlab(box, 2);
    for (Solver solver : {Solver::jacobi, Solver::progressive}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 64;
        settings.solve.tolerance = 1e-5;
        settings.specular.maxDepth = kMaxSpecularDepth;  // the slab is a light guide (see above)
        const RadiositySolution s = solveRadiosityCpu(box.scene, box.mesh, settings);
        double lo = 1e9, hi = 0.0;
        for (size_t i = 0; i < before; ++i) {
            lo = std::min(lo, s.result.radiosity[i].x);
            hi = std::max(hi, s.result.radiosity[i].x);
        }
        std::printf("glass slab, %s: diffuse walls read %.5f .. %.5f\n", solverName(solver), lo, hi);
        EXPECT_NEAR(lo, 2.0, 0.02) << solverName(solver);
        EXPECT_NEAR(hi, 2.0, 0.02) << solverName(solver);
    }
}

// --max-depth 0 (or no specular material) gives the plain hemicube's rows, bit for bit.
// Elements in a room lit only through a mirror (mirror_lit_room: a baffle hides the light from the
// floor, the mirror shows it). Split elements re-gather their main senders' light by shadow rays
// (ray_factors.h), which stop at the mirror; their senders' extended rows add what comes through it
// (ElementRowSource::specularRows). The image with elements is the patches' image within 2 % of its
// mean (measured 0.75 % progressive); without the mirror part it read 0.29 of it. The gathering
// solvers take the extended rows whole.
TEST(ExtendedElements, ARoomLitOnlyThroughAMirrorKeepsItsLightWhenSplit) {
    const auto dir = test::scratchDir("extended_elements");
    const std::string base = "render " + test::scenePath("mirror_lit_room.gltf").string() +
                             " --device cpu --width 48 --height 48 --direct patch --quality draft --quiet";
    auto mean = [](const ImageRGB& image) {
        double sum = 0.0;
        for (float v : image.rgb) sum += v;
        return sum / double(image.rgb.size());
    };
    for (const std::string solver : {"progressive", "jacobi"}) {
        const auto patches = dir / (solver + "_patches.exr"), elements = dir / (solver + "_elements.exr");
        const auto p = test::runLuz(base + " --solver " + solver + " -o " + patches.string());
        ASSERT_EQ(p.exitCode, 0) << p.output;
        const auto e = test::runLuz(base + " --solver " + solver + " --subdivide-threshold 0.1 -o " + elements.string() +
                                    " --stats " + (dir / "e.json").string());
        ASSERT_EQ(e.exitCode, 0) << e.output;
        std::ifstream in(dir / "e.json");
        const auto stats = nlohmann::json::parse(in);
        EXPECT_GT(stats["elements"].get<int>(), stats["patches"].get<int>()) << solver << ": nothing was split";
        const double a = mean(readExr(elements)), b = mean(readExr(patches));
        std::printf("%s: elements %.5g, patches %.5g (ratio %.4f), %d elements on %d patches\n", solver.c_str(), a, b,
                    a / b, stats["elements"].get<int>(), stats["patches"].get<int>());
        EXPECT_NEAR(a / b, 1.0, 0.02) << solver;
    }
}

TEST(ExtendedRows, DepthZeroIsThePlainHemicube) {
    const test::MirrorBox box = test::mirrorBox(4, 0.5f, 1.0f, 1.0f);
    SpecularPathOptions none;
    none.maxDepth = 0;
    EXPECT_EQ(makeSpecularPaths(box.scene, box.mesh, none), nullptr);
}

}  // namespace
}  // namespace luz
