// Every shot of progressive refinement conserves energy (issue 16 item 1), on hostile geometry of
// our own making (support/hostile_meshes.h): the receiver factors of any shooter deliver at most
// what the shooter's hemicube sees (sum_j A_j F_ji <= A_i), so a shot distributes at most rho_max
// times the power it shoots and the unshot power never grows, shot after shot. The CPU path here;
// the device's in shot_energy_gpu_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/progressive_stepper.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/shooting/shot_balance.h"
#include "support/extreme_scenes.h"
#include "support/hostile_meshes.h"
#include "support/mirror_box.h"

namespace luz {
namespace {

constexpr double kRho = 0.9;

class ShotEnergy : public ::testing::TestWithParam<size_t> {};

// sum_j A_j F_ji / A_i <= 1 for every shooter. Slack 1e-5: the factors are float32 (2^-24
// relative each) summed over a few hundred receivers.
TEST_P(ShotEnergy, NoShooterDeliversMoreThanItSends) {
    const test::HostileMesh h = test::hostileMeshes()[GetParam()];
    SCOPED_TRACE(h.name);
    HemicubeSettings settings;
    settings.resolution = 64;
    const HemicubeCpu hemicube(h.mesh, settings);
    const FormFactorRowFn rows = shootingRowFn(h.mesh, hemicube);
    std::vector<float> row(h.mesh.size());
    double worst = 0.0;
    for (uint32_t i = 0; i < h.mesh.size(); ++i) {
        rows(i, row);
        double delivered = 0.0;
        for (uint32_t j = 0; j < h.mesh.size(); ++j) {
            ASSERT_GE(row[j], 0.0f);
            // F_ij = A_j F_ji / A_i <= 1 for each receiver alone.
            ASSERT_LE(double(row[j]) * h.mesh.patches[j].area, double(h.mesh.patches[i].area) * (1.0 + 1e-6)) << i << " -> " << j;
            delivered += double(row[j]) * h.mesh.patches[j].area;
        }
        worst = std::max(worst, delivered / h.mesh.patches[i].area);
    }
    EXPECT_LE(worst, 1.0 + 1e-5);
}

// The furnace problem (every patch emits pi, reflects 0.9) solved by progressive refinement with
// those factors: the unshot fraction after each shot is at most the one before (1e-9 relative:
// double sums); no patch above the bound E / (1 - rho) = 10 pi by more than the discretised view
// excess physical_bounds.h allows for (kViewExcess rho / (1 - rho), 27 % here), and luz render's
// check passes. Measured: 1.147 of the bound on the room wall facing the nested coincident boxes
// (its receiver factors' view sums to 1.02, near occluders the shooter's visibility samples
// differently), 1.033 and 1.037 next to the stacked quads and the tiny patch, under 0.94 elsewhere.
TEST_P(ShotEnergy, UnshotPowerNeverGrowsAndTheBoundHolds) {
    const test::HostileMesh h = test::hostileMeshes()[GetParam()];
    SCOPED_TRACE(h.name);
    HemicubeSettings settings;
    settings.resolution = 64;
    const HemicubeCpu hemicube(h.mesh, settings);
    const RadiosityProblem problem = test::furnaceProblem(h.mesh, kRho);
    SolveOptions options;
    options.tolerance = 1e-4;
    ProgressiveStepper stepper(shootingRowFn(h.mesh, hemicube), problem, options);
    while (!stepper.done()) stepper.step();
    const SolveResult r = stepper.result();
    ASSERT_GT(r.history.size(), h.mesh.size());
    for (size_t k = 1; k < r.history.size(); ++k)
        ASSERT_LE(r.history[k], r.history[k - 1] * (1.0 + 1e-9)) << "shot " << k;
    EXPECT_TRUE(r.converged) << r.message;
    double worst = 0.0;
    for (const auto& b : r.radiosity) worst = std::max({worst, b.x, b.y, b.z});
    EXPECT_LE(worst, 10.0 * std::numbers::pi * (1.0 + kViewExcess * kRho / (1.0 - kRho)));
    std::printf("%s: max B %.4f of E / (1 - rho)\n", h.name.c_str(), worst / (10.0 * std::numbers::pi));
    const auto v = findBoundViolation(r.radiosity, radiosityBound(problem), r.errorBound);
    EXPECT_FALSE(v.has_value()) << "patch " << v->index << " (of " << h.mesh.size() << ", normal "
                                << h.mesh.patches[v->index].normal.x << "," << h.mesh.patches[v->index].normal.y << ","
                                << h.mesh.patches[v->index].normal.z << ") B " << v->value.x << " > " << v->allowed
                                << "; error bound " << r.errorBound;
}

INSTANTIATE_TEST_SUITE_P(Hostile, ShotEnergy, ::testing::Range<size_t>(0, 5));

// Shots through a mirror (extended form factors, shooting.h's addSpecularShot): the closed box with
// a mirror wall (lossless, and k_r = 0.5) and a mirror on two opposite walls (paths bounce between
// them up to --max-depth): no shooter delivers more than it sends (1e-5: float32 factors), and the
// unshot power never grows (walls rho 0.9).
TEST(ShotEnergyMirror, ShotsThroughMirrorsConserveEnergy) {
    struct Case {
        float kr;
        std::vector<uint32_t> mirrors;
    };
    for (const Case& c : {Case{1.0f, {0}}, Case{0.5f, {0}}, Case{0.9f, {0, 1}}}) {
        SCOPED_TRACE(testing::Message() << "k_r " << c.kr << ", " << c.mirrors.size() << " mirror(s)");
        const test::MirrorBox box = test::mirrorBox(5, 0.9f, 1.0f, c.kr, c.mirrors);
        HemicubeSettings settings;
        settings.resolution = 64;
        const HemicubeCpu hemicube(box.mesh, settings, makeSpecularPaths(box.scene, box.mesh, {}));
        ASSERT_NE(hemicube.specularPaths(), nullptr);
        const FormFactorRowFn rows = shootingRowFn(box.mesh, hemicube);
        std::vector<float> row(box.mesh.size());
        double worst = 0.0, selfSeen = 0.0;
        for (uint32_t i = 0; i < box.mesh.size(); ++i) {
            rows(i, row);
            double delivered = 0.0;
            for (uint32_t j = 0; j < box.mesh.size(); ++j) {
                ASSERT_GE(row[j], 0.0f);
                delivered += double(row[j]) * box.mesh.patches[j].area;
            }
            selfSeen = std::max(selfSeen, double(row[i]));
            worst = std::max(worst, delivered / box.mesh.patches[i].area);
        }
        EXPECT_LE(worst, 1.0 + 1e-5);
        // The wall facing a single mirror sees itself (between two facing mirrors only the
        // mirrors face each other: the side walls' images are coplanar with them).
        if (c.mirrors.size() == 1) EXPECT_GT(selfSeen, 0.0) << "the wall facing the mirror sees itself";
        const RadiosityProblem problem = RadiosityProblem::fromScene(box.scene, box.mesh);
        SolveOptions options;
        options.tolerance = 1e-4;
        ProgressiveStepper stepper(rows, problem, options);
        while (!stepper.done()) stepper.step();
        const SolveResult r = stepper.result();
        for (size_t k = 1; k < r.history.size(); ++k)
            ASSERT_LE(r.history[k], r.history[k - 1] * (1.0 + 1e-9)) << "shot " << k;
        EXPECT_TRUE(r.converged) << r.message;
    }
}

// The closed form's far field (shooting.h, pointToPolygonFactor): random triangles and quads
// (slivers and irregular quads among them) at random orientations, wholly in front of the point,
// their radius about the area centroid just under 1/kFarPolygonRatio of the distance d: within
// 0.45 % of a / (pi d^2), what the polygon gives facing the point squarely (the facing disk's
// second-order error is 1/16^2 = 0.39 %; measured 0.375 %; it was 1.2 % with the vertex mean for
// a centroid). Relative to the factor itself it is larger near grazing, where the factor
// vanishes (measured 2.7 % where the factor is above a tenth of the facing one). Just inside the
// ratio, or with a corner behind the point's plane, it is the closed form itself, bit for bit.
TEST(FarField, WithinItsStatedErrorOfTheClosedForm) {
    uint64_t state = 0x9e3779b97f4a7c15ull;
    auto uniform = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * 0x1.0p-53;
    };
    auto direction = [&] {
        for (;;) {
            const glm::dvec3 v(2 * uniform() - 1, 2 * uniform() - 1, 2 * uniform() - 1);
            const double l = glm::length(v);
            if (l > 0.1 && l < 1.0) return v / l;
        }
    };
    const glm::dvec3 p(0.3, -0.2, 0.1), n = glm::normalize(glm::dvec3(0.2, 0.1, 1.0));
    double worst = 0.0, worstRelative = 0.0;
    int farCases = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const size_t corners = trial % 2 ? 4 : 3;
        // A planar polygon about the origin: random in-plane points (a quad kept convex by angle order).
        const glm::dvec3 normal = direction();
        const glm::dvec3 u = glm::normalize(glm::cross(normal, std::abs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
        const glm::dvec3 v = glm::cross(normal, u);
        const double stretch = 0.05 + 0.95 * uniform();  // slivers too
        std::array<glm::dvec3, 4> poly;
        for (size_t k = 0; k < corners; ++k) {
            const double angle = 2 * std::numbers::pi * (double(k) + 0.8 * uniform()) / double(corners);
            poly[k] = (0.3 + 0.7 * uniform()) * (std::cos(angle) * u + stretch * std::sin(angle) * v);
        }
        // The area centroid (of the two triangles of a quad).
        const double a0 = glm::length(glm::cross(poly[1] - poly[0], poly[2] - poly[0]));
        const double a1 = corners == 4 ? glm::length(glm::cross(poly[2] - poly[0], poly[3] - poly[0])) : 0.0;
        const glm::dvec3 centroid = (a0 * (poly[0] + poly[1] + poly[2]) / 3.0 +
                                     a1 * (corners == 4 ? (poly[0] + poly[2] + poly[3]) / 3.0 : glm::dvec3(0.0))) / (a0 + a1);
        double radius = 0.0;
        for (size_t k = 0; k < corners; ++k) radius = std::max(radius, glm::length(poly[k] - centroid));
        // Somewhere in front of p, at the threshold distance (a hair beyond) or a hair inside it.
        glm::dvec3 dir = direction();
        if (glm::dot(dir, n) < 0.05) dir = glm::normalize(dir + n * (0.05 - glm::dot(dir, n) + 0.05));
        const bool beyond = trial % 3 != 0;
        const double distance = radius * kFarPolygonRatio * (beyond ? 1.0 + 1e-6 : 1.0 - 1e-6);
        bool inFront = true;
        for (size_t k = 0; k < corners; ++k) {
            poly[k] += p + dir * distance - centroid;
            inFront = inFront && glm::dot(poly[k] - p, n) > 0.0;
        }
        const std::span<const glm::dvec3> polygon(poly.data(), corners);
        const double exact = pointToPolygonFormFactor(p, n, polygon);
        const double fast = pointToPolygonFactor(p, n, polygon);
        if (!beyond || !inFront) {
            ASSERT_EQ(fast, exact) << "trial " << trial;
            continue;
        }
        ASSERT_GT(exact, 0.0);
        ++farCases;
        // Relative to what the polygon would give facing p squarely, a / (pi d^2): near grazing
        // (cos_s or cos_p near 0) the factor itself vanishes and a relative error means nothing.
        double a = glm::length(glm::cross(poly[1] - poly[0], poly[2] - poly[0]));
        if (corners == 4) a += glm::length(glm::cross(poly[2] - poly[0], poly[3] - poly[0]));
        const double facing = 0.5 * a / (std::numbers::pi * distance * distance);
        worst = std::max(worst, std::abs(fast - exact) / facing);
        worstRelative = std::max(worstRelative, exact > 0.1 * facing ? std::abs(fast / exact - 1.0) : 0.0);
    }
    EXPECT_GT(farCases, 5000);
    EXPECT_LE(worst, 4.5e-3);
    std::printf("far field: worst error %.3g of the facing factor, %.3g relative where over a tenth of it, over %d polygons\n",
                worst, worstRelative, farCases);
}

}  // namespace
}  // namespace luz

namespace luz {
namespace {

// The column bound on hand-made rows (radiosity/solve/shooting/shot_balance.h): three unit-area
// patches whose receivers 0 and 1 collect 1.2 and 1.5 of their hemisphere. Columns 0 and 1 are
// scaled to 1; rows 0 and 1 give what that took from them (0.3 and 0.083) to receiver 2, the one
// with room they reach, so they deliver what they did (1.0 and 0.8); row 2 reaches no receiver
// with room and delivers 0.983 instead of 1.3. Then no column is above 1: one pass.
TEST(ShotBalance, ColumnsAboveOneComeDownAndRowsGiveTheRestToReceiversWithRoom) {
    PatchMesh mesh;
    mesh.patches.resize(3);
    for (Patch& p : mesh.patches) p.area = 1.0f;
    std::vector<float> rows = {0.0f, 0.9f, 0.1f,   // shooter 0's F_j0
                               0.5f, 0.0f, 0.3f,   // shooter 1's
                               0.7f, 0.6f, 0.0f};  // shooter 2's
    const std::vector<float> before = rows;
    const ShotBalance b = balanceShots(mesh, rows, 3);
    EXPECT_EQ(b.receiversAbove, 2u);
    EXPECT_NEAR(b.largestColumn, 1.5, 1e-6);
    std::array<double, 3> column{};
    for (size_t i = 0; i < 3; ++i) {
        double was = 0.0, now = 0.0;
        for (size_t j = 0; j < 3; ++j) {
            column[j] += rows[i * 3 + j];
            was += before[i * 3 + j];
            now += rows[i * 3 + j];
            EXPECT_EQ(rows[i * 3 + j] == 0.0f, before[i * 3 + j] == 0.0f) << "a row reaches only whom it reached";
        }
        EXPECT_LE(now, was + 1e-6) << "row " << i;
    }
    for (size_t j = 0; j < 3; ++j) EXPECT_LE(column[j], 1.0 + 1e-6) << "receiver " << j;
    EXPECT_NEAR(column[0], 1.0, 1e-6);
    EXPECT_NEAR(column[1], 1.0, 1e-6);
    EXPECT_NEAR(column[2], 0.4 + 0.3 + (0.5 - 0.5 / 1.2), 1e-6);
    EXPECT_NEAR(rows[0] + rows[1] + rows[2], 1.0, 1e-6);
    EXPECT_NEAR(rows[3] + rows[4] + rows[5], 0.8, 1e-6);
    EXPECT_NEAR(rows[6] + rows[7] + rows[8], 0.7 / 1.2 + 0.6 / 1.5, 1e-6);
    EXPECT_EQ(b.passes, 1u);
    EXPECT_NEAR(b.delivered, (column[0] + column[1] + column[2]) / 3.1, 1e-6);  // of 1.0 + 0.8 + 1.3
}

// Rows whose columns are all within 1 are left exactly as they were.
TEST(ShotBalance, RowsWithinTheBoundAreUntouched) {
    PatchMesh mesh;
    mesh.patches.resize(3);
    for (Patch& p : mesh.patches) p.area = 1.0f;
    std::vector<float> rows = {0.0f, 0.5f, 0.4f, 0.5f, 0.0f, 0.5f, 0.4f, 0.5f, 0.0f};
    const std::vector<float> before = rows;
    const ShotBalance b = balanceShots(mesh, rows, 3);
    EXPECT_EQ(b.receiversAbove, 0u);
    EXPECT_EQ(b.passes, 0u);
    EXPECT_EQ(rows, before);
}

}  // namespace
}  // namespace luz
