// Tests of the CPU hemicube form factors (Cohen & Greenberg 1985) against Howell's closed forms.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "cli/options.h"
#include "core/error.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "support/patch_builder.h"
#include "shared/hemicube.h"

namespace luz {
namespace {

constexpr double kPiD = 3.14159265358979323846;

using test::MeshBuilder;

// Exact form factor from a point (unit normal n) to a polygon wholly above its tangent plane:
// Lambert's contour integral, F = 1/(2 pi) sum_k angle(a_k, a_k+1) n . unit(a_k x a_k+1).
double pointToPolygon(glm::dvec3 x, glm::dvec3 n, const std::vector<glm::dvec3>& polygon) {
    double sum = 0.0;
    for (size_t k = 0; k < polygon.size(); ++k) {
        const glm::dvec3 a = polygon[k] - x, b = polygon[(k + 1) % polygon.size()] - x;
        const double angle = std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
        sum += angle * glm::dot(n, glm::normalize(glm::cross(a, b)));
    }
    return std::abs(sum) / (2.0 * kPiD);
}

struct SurfaceResult {
    double formFactor = 0.0;  // hemicube, area-weighted over the senders
    double pointError = 0.0;  // area-weighted mean |hemicube - exact| of the point-to-area factors
    double pointExact = 0.0;  // exact point-to-area factors, area-weighted (the sender midpoint rule)
};

// Senders [s0, s1) to the receiver surface of patches [r0, r1) whose outline is `outline`: the
// area-weighted mean of the senders' row sums over the receivers is the surface-to-surface form
// factor (midpoint rule over the senders); each row sum is also checked against the exact
// point-to-polygon factor from the same eye, which isolates the hemicube's own error.
SurfaceResult surfaceFormFactor(const PatchMesh& mesh, uint32_t resolution, uint32_t s0, uint32_t s1,
                                uint32_t r0, uint32_t r1, const std::vector<glm::dvec3>& outline) {
    HemicubeCpu hemicube(mesh, {resolution});
    std::vector<float> row(mesh.size());
    SurfaceResult result;
    double area = 0.0;
    for (uint32_t i = s0; i < s1; ++i) {
        hemicube.formFactorRow(i, row);
        double sum = 0.0;
        for (uint32_t j = r0; j < r1; ++j) sum += row[j];
        const Patch& p = mesh.patches[i];
        const glm::dvec3 eye = glm::dvec3(p.centre) + glm::dvec3(p.normal) * double(hemicube.eyeOffset());
        const double exact = pointToPolygon(eye, glm::dvec3(p.normal), outline);
        result.formFactor += p.area * sum;
        result.pointError += p.area * std::abs(sum - exact);
        result.pointExact += p.area * exact;
        area += p.area;
    }
    result.formFactor /= area;
    result.pointError /= area;
    result.pointExact /= area;
    return result;
}

TEST(Hemicube, DeltaFormFactorsSumToOne) {
    const uint32_t n = 128;
    PatchMesh empty;
    HemicubeCpu hemicube(empty, {n});
    double sum = 0.0;
    for (uint32_t face = 0; face < shared::kHemicubeFaces; ++face) {
        const auto dff = hemicube.deltaFormFactors(face);
        EXPECT_EQ(dff.size(), face == 0 ? n * n : n * n / 2);
        for (double d : dff) {
            EXPECT_GT(d, 0.0);
            sum += d;
        }
    }
    // Normalised in double: only summation rounding of 49152 terms is left.
    EXPECT_NEAR(sum, 1.0, 1e-12);
    // Unnormalised, the midpoint rule over the faces converges to the exact solid-angle integral
    // (1) as O(1/N^2); at N = 128 it is well inside 1 %, which shows the formulas are right.
    EXPECT_NEAR(hemicube.unnormalisedSum(), 1.0, 0.01);
    double direct = 0.0;  // the same sum straight from the shared header
    for (uint32_t face = 0; face < shared::kHemicubeFaces; ++face) {
        const shared::uvec2 cells = shared::hemicubeFaceCells(face, n);
        for (uint32_t j = 0; j < cells.y; ++j)
            for (uint32_t i = 0; i < cells.x; ++i)
                direct += shared::hemicubeDeltaFormFactor(face, shared::hemicubeCellCentre(face, i, j, n), n);
    }
    EXPECT_NEAR(direct, hemicube.unnormalisedSum(), 1e-9);
}

TEST(Hemicube, RejectsBadSettings) {
    PatchMesh empty;
    EXPECT_THROW(HemicubeCpu(empty, {6}), Error);
    EXPECT_THROW(HemicubeCpu(empty, {33}), Error);
    EXPECT_THROW(HemicubeCpu(empty, {64, -1.0f}), Error);
}

// Checks one Howell configuration at a coarse and a fine hemicube: the hemicube's own error (its
// point-to-area factors against the exact ones) must shrink with N, and the surface-to-surface
// result must match the closed form within `tolerance` (relative).
void checkHowell(const char* name, const PatchMesh& mesh, uint32_t senders, uint32_t receivers,
                 const std::vector<glm::dvec3>& outline, double exact, double tolerance) {
    const SurfaceResult low = surfaceFormFactor(mesh, 16, 0, senders, senders, senders + receivers, outline);
    const SurfaceResult high = surfaceFormFactor(mesh, 256, 0, senders, senders, senders + receivers, outline);
    std::printf("%s: F(N=16) %.7f F(N=256) %.7f exact %.7f (sender midpoint rule alone %.7f); "
                "mean point error N=16 %.2e N=256 %.2e\n",
                name, low.formFactor, high.formFactor, exact, high.pointExact, low.pointError, high.pointError);
    // Aliasing along the receiver's outline falls roughly as 1/N; from 16 to 256 it must at least
    // halve (it falls ~10x in practice).
    EXPECT_LT(high.pointError, 0.5 * low.pointError) << name;
    EXPECT_LT(std::abs(high.formFactor - exact), std::abs(low.formFactor - exact)) << name;
    EXPECT_NEAR(high.formFactor, exact, tolerance * exact) << name;
}

std::vector<glm::dvec3> squareOutline(glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v) {
    return {origin, origin + u, origin + u + v, origin + v};
}

// Howell's catalogue C-11: two parallel coaxial unit squares at distance 1.
TEST(Hemicube, ParallelSquaresMatchHowell) {
    MeshBuilder b;
    b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 16);    // sender, +z
    b.grid(glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), 4);  // receiver, -z
    // 0.2 %: the 16 x 16 midpoint rule over the sender is 0.06 % high (the exact point factors
    // averaged over the senders give 0.199947); the hemicube's own mean error at N = 256 is
    // ~2e-5, averaged over 256 differently rotated senders.
    checkHowell("parallel squares", b.mesh, 256, 16,
                squareOutline(glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0), glm::dvec3(1, 0, 0)), 0.1998249, 0.002);
}

// Howell's catalogue C-14: perpendicular unit squares sharing an edge.
TEST(Hemicube, PerpendicularSquaresMatchHowell) {
    MeshBuilder b;
    b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 16);  // sender z = 0, +z
    b.grid(glm::vec3(0.0f), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), 4);   // receiver x = 0, +x
    // 0.2 %: the point factor is steep next to the shared edge, yet the 16 x 16 midpoint rule
    // is only 0.015 % low here (0.200013); the hemicube's own mean error at N = 256 is ~1.5e-4,
    // largest for senders next to the edge, where the receiver fills half the side faces.
    checkHowell("perpendicular squares", b.mesh, 256, 16,
                squareOutline(glm::dvec3(0.0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)), 0.2000438, 0.002);
}

// Howell's catalogue C-41: coaxial parallel discs of radius 1 at distance 1, F = (3 - sqrt 5) / 2.
TEST(Hemicube, CoaxialDiscsMatchHowell) {
    MeshBuilder b;
    const uint32_t sectors = 64, rings = 12, perDisc = sectors * rings;
    b.disc(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 1.0f, sectors, rings);     // +z
    b.disc(glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, -1, 0), 1.0f, sectors, rings);  // -z
    std::vector<glm::dvec3> outline;  // the receiver's outer ring: a regular 64-gon
    const uint32_t receiverBase = 1 + sectors * rings + 1;  // sender's vertices, then the centre
    for (uint32_t s = 0; s < sectors; ++s)
        outline.push_back(glm::dvec3(b.mesh.vertices[receiverBase + (rings - 1) * sectors + s]));
    // 0.2 %: the 64-gons have 0.16 % less area than the discs (as discs of equal area the exact
    // factor would be 0.38169, 0.07 % low) and the midpoint rule over 12 x 64 senders adds about
    // as much the other way (the exact point factors to the 64-gon, averaged over the senders,
    // give 0.381945); the hemicube's own mean error at N = 256 is ~5e-5.
    checkHowell("coaxial discs", b.mesh, perDisc, perDisc, outline, 0.3819660, 0.002);
}

// Worst relative reciprocity error |A_i F_ij - A_j F_ji| / mean over pairs whose centres are
// both at least `clearance` from the other's plane, and the aggregate error over all pairs.
struct Reciprocity {
    double worstFar = 0.0;
    double aggregate = 0.0;
};
Reciprocity reciprocity(const PatchMesh& mesh, const std::vector<float>& f, float clearance) {
    const size_t count = mesh.size();
    Reciprocity r;
    double diff = 0.0, total = 0.0;
    for (size_t i = 0; i < count; ++i)
        for (size_t j = i + 1; j < count; ++j) {
            const Patch &pi = mesh.patches[i], &pj = mesh.patches[j];
            const double aij = pi.area * double(f[i * count + j]);
            const double aji = pj.area * double(f[j * count + i]);
            diff += std::abs(aij - aji);
            total += 0.5 * (aij + aji);
            const float gap = std::min(std::abs(glm::dot(pj.normal, pi.centre - pj.centre)),
                                       std::abs(glm::dot(pi.normal, pj.centre - pi.centre)));
            if (gap >= clearance && aij + aji > 0.0)
                r.worstFar = std::max(r.worstFar, std::abs(aij - aji) / (0.5 * (aij + aji)));
        }
    r.aggregate = diff / total;
    return r;
}

TEST(Hemicube, ClosedBoxRowSums) {
    MeshBuilder b;
    b.box(4);
    const size_t count = b.mesh.size();
    const std::vector<float> f = HemicubeCpu(b.mesh, {128}).formFactorMatrix();
    bool diagonalZero = true;
    const double worst = test::worstRowSumError(f, count, &diagonalZero);
    EXPECT_TRUE(diagonalZero);
    // Every cell's ray meets some wall from the front and shared edges are rasterized exactly
    // once, so each row sums to the normalised 1 up to float rounding of its ~80 entries
    // (measured 2e-8); a lost or doubled top-face cell would cost >= 8.6e-6 (the corner cell,
    // (2/N)^2 / 9 pi), most side-face cells more than 1e-6.
    EXPECT_LT(worst, 1e-6);
}

TEST(Hemicube, TiledReceiverCoversWhatItsUnionCovers) {
    // A 2 x 2 square 0.5 above 3 x 3 senders, as one patch (its cells found by the wide span
    // search, across all five faces) and as 96 x 96 tiles about 2.7 cells wide at N = 128 (each
    // row tested cell by cell, the narrow path): every cell the square covers goes to exactly one
    // tile, so the tiles' factors sum to the square's. A lost or doubled cell anywhere on the
    // square costs at least 7e-6 (a side-face cell at its lowest, 26 degrees up); rounding is
    // the square's float factor, ~0.35 to 3e-8 (measured worst 2.5e-8), and far less for the tiles.
    auto build = [](uint32_t tiles) {
        MeshBuilder b;
        b.grid(glm::vec3(-0.5f, -0.5f, 0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 3);     // senders, +z
        b.grid(glm::vec3(-1.0f, -1.0f, 0.5f), glm::vec3(0, 2, 0), glm::vec3(2, 0, 0), tiles);  // receiver, -z
        return b.mesh;
    };
    const PatchMesh whole = build(1), tiled = build(96);
    // The same eye offset for both: by default it is capped by the smallest patch, which the
    // tiles change; this fraction of the (shared) bounding diagonal is below both caps.
    HemicubeSettings settings{128, 1e-6f};
    const HemicubeCpu wholeCube(whole, settings), tiledCube(tiled, settings);
    std::vector<float> wholeRow(whole.size()), tiledRow(tiled.size()), wholeSeen(whole.size()), tiledSeen(tiled.size());
    double worst = 0.0;
    for (uint32_t i = 0; i < 9; ++i) {
        const Patch& sender = whole.patches[i];
        const HemicubeView view{sender.centre, sender.normal, i, i, 1};
        wholeCube.formFactorRow(view, wholeRow, wholeSeen);
        tiledCube.formFactorRow(view, tiledRow, tiledSeen);
        double sum = 0.0;
        for (size_t j = 9; j < tiled.size(); ++j) sum += tiledRow[j];
        EXPECT_GT(wholeRow[9], 0.3f) << "sender " << i;
        worst = std::max(worst, std::abs(sum - double(wholeRow[9])));
    }
    std::printf("tiled receiver: worst |sum of tiles - square| %.3g\n", worst);
    EXPECT_LT(worst, 2e-6);
}

TEST(Hemicube, ClosedBoxReciprocity) {
    // Far pairs (each centre at least one patch width, 0.5, from the other's plane): reciprocity is broken only by aliasing, which falls as ~1/N (measured worst: 6.3 % at
    // N = 64, 1.2 % at N = 256).
    MeshBuilder coarse;
    coarse.box(2);
    const Reciprocity low = reciprocity(coarse.mesh, HemicubeCpu(coarse.mesh, {64}).formFactorMatrix(), 0.5f);
    const Reciprocity high = reciprocity(coarse.mesh, HemicubeCpu(coarse.mesh, {256}).formFactorMatrix(), 0.5f);
    // All pairs: near pairs (a patch next to the other's plane) carry the hemicube's point-to-
    // area error, which no resolution removes (measured 5.1 % aggregate at N = 128, 5.7 % at 512).
    MeshBuilder fine;
    fine.box(4);
    const Reciprocity all = reciprocity(fine.mesh, HemicubeCpu(fine.mesh, {128}).formFactorMatrix(), 0.5f);
    std::printf("box reciprocity: far pairs worst %.4f (N=64) %.4f (N=256); all pairs aggregate %.4f\n",
                low.worstFar, high.worstFar, all.aggregate);
    EXPECT_LT(high.worstFar, 0.5 * low.worstFar);
    EXPECT_LT(high.worstFar, 0.02);
    EXPECT_LT(all.aggregate, 0.08);
}

TEST(Hemicube, BackFacesAbsorb) {
    // Sender at z = 0 looking up; a 4 x 4 occluder at z = 0.5; a receiver at z = 1 facing down.
    auto build = [](float occluderNormalZ) {
        MeshBuilder b;
        b.grid(glm::vec3(-0.5f, -0.5f, 0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 1);  // sender +z
        b.grid(glm::vec3(-1.0f, -1.0f, 1.0f), glm::vec3(0, 2, 0), glm::vec3(2, 0, 0), 1);  // receiver -z
        if (occluderNormalZ > 0.0f)
            b.grid(glm::vec3(-2.0f, -2.0f, 0.5f), glm::vec3(4, 0, 0), glm::vec3(0, 4, 0), 1);
        else if (occluderNormalZ < 0.0f)
            b.grid(glm::vec3(-2.0f, -2.0f, 0.5f), glm::vec3(0, 4, 0), glm::vec3(4, 0, 0), 1);
        return b.mesh;
    };
    std::vector<float> row(3);
    const PatchMesh open = build(0.0f);
    std::vector<float> openRow(2);
    HemicubeCpu(open, {64}).formFactorRow(0, openRow);
    EXPECT_GT(openRow[1], 0.1f);  // without the occluder the receiver is seen (point factor 0.55)

    const PatchMesh away = build(1.0f);  // occluder seen from its back: occludes, receives nothing
    HemicubeCpu(away, {64}).formFactorRow(0, row);
    EXPECT_EQ(row[1], 0.0f);
    EXPECT_EQ(row[2], 0.0f);

    const PatchMesh facing = build(-1.0f);  // occluder facing the sender: it takes what it covers
    HemicubeCpu(facing, {64}).formFactorRow(0, row);
    EXPECT_EQ(row[1], 0.0f);
    EXPECT_GT(row[2], 0.5f);
}

TEST(Hemicube, ClutteredBoxRowsAreSane) {
    // 300 randomly placed and oriented one-sided triangles inside the box (many cross each
    // other, pass close to eyes and are seen edge-on): every entry is finite and >= 0, and no
    // row exceeds 1 by more than float rounding (1e-6), since back faces only take away.
    MeshBuilder b;
    b.box(3);
    uint32_t state = 12345u;
    auto random = [&state] {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    };
    for (int t = 0; t < 300; ++t) {
        const glm::vec3 c(0.1f + 0.8f * random(), 0.1f + 0.8f * random(), 0.1f + 0.8f * random());
        const uint32_t v0 = b.vertex(c);
        const uint32_t v1 = b.vertex(c + 0.2f * glm::vec3(random() - 0.5f, random() - 0.5f, random() - 0.5f));
        const uint32_t v2 = b.vertex(c + 0.2f * glm::vec3(random() - 0.5f, random() - 0.5f, random() - 0.5f));
        b.patch({v0, v1, v2});
        ++b.mesh.surfaceCount;
    }
    const size_t count = b.mesh.size();
    const std::vector<float> f = HemicubeCpu(b.mesh, {64}).formFactorMatrix();
    double worst = 0.0;
    for (size_t i = 0; i < count; ++i) {
        double sum = 0.0;
        for (size_t j = 0; j < count; ++j) {
            ASSERT_TRUE(std::isfinite(f[i * count + j]) && f[i * count + j] >= 0.0f);
            sum += f[i * count + j];
        }
        worst = std::max(worst, sum);
    }
    EXPECT_LE(worst, 1.0 + 1e-6);
}

TEST(Hemicube, MatrixIndependentOfThreadCount) {
    MeshBuilder b;
    b.box(6);
    b.disc(glm::vec3(0.5f, 0.5f, 0.4f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 0.2f, 12, 2);  // occluder
    HemicubeCpu hemicube(b.mesh, {64});
    std::vector<float> one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = hemicube.formFactorMatrix();
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = hemicube.formFactorMatrix();
    }
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0);
    std::vector<float> row(b.mesh.size());
    hemicube.formFactorRow(7, row);
    EXPECT_EQ(std::memcmp(row.data(), one.data() + 7 * row.size(), row.size() * sizeof(float)), 0);
}

// Timing of the reference (run with --gtest_also_run_disabled_tests): ~2000 patches, N = 128.
// A receiver smaller than a hemicube cell is aliased: it gets a whole cell's delta form factor or
// none. So the resolution must grow with the mesh (hemicubeForPatches, cli/options.h: 24 cells a
// patch over the 3 n^2, what the draft and default presets have): a sender 0.5 under a
// 2 x 2 receiver cut into k x k tiles, each tile's row entry against its closed form, the mean
// |error| over the tiles relative to the mean exact factor: measured 0.065 / 0.167 / 0.415 at a
// fixed 128 for 64^2 / 128^2 / 256^2 tiles, 0.038 / 0.039 / 0.039 at the fitted 192 / 368 / 736
// (bounds 0.05, and the fixed one at 256^2 tiles 5 times the fitted). And the rule itself: the
// draft and default presets' meshes keep 64 and 128, high's 8 000 patches get 256.
TEST(Hemicube, ResolutionFittedToTheMeshKeepsSmallReceiversResolved) {
    EXPECT_EQ(hemicubeForPatches(128, 2000), 128u);
    EXPECT_EQ(hemicubeForPatches(128, 8000), 256u);
    EXPECT_EQ(hemicubeForPatches(64, 500), 64u);
    EXPECT_EQ(hemicubeForPatches(128, 15000), 352u);
    EXPECT_EQ(hemicubeForPatches(128, 30000), 496u);
    EXPECT_EQ(hemicubeForPatches(128, 100000000), 2048u);
    auto tileError = [](uint32_t k, uint32_t resolution) {
        MeshBuilder b;
        b.grid(glm::vec3(-0.01f, -0.01f, 0.0f), glm::vec3(0.02f, 0, 0), glm::vec3(0, 0.02f, 0), 1);  // sender, +z
        b.grid(glm::vec3(-1.0f, -1.0f, 0.5f), glm::vec3(0, 2, 0), glm::vec3(2, 0, 0), k);          // receiver, -z
        const HemicubeCpu cube(b.mesh, {resolution});
        std::vector<float> row(b.mesh.size());
        cube.formFactorRow(0, row);
        const Patch& sender = b.mesh.patches[0];
        const glm::dvec3 eye = glm::dvec3(sender.centre) + glm::dvec3(sender.normal) * double(cube.eyeOffset());
        double error = 0.0, exact = 0.0;
        for (uint32_t j = 1; j < b.mesh.size(); ++j) {
            std::vector<glm::dvec3> outline;
            for (uint32_t c = 0; c < b.mesh.patches[j].cornerCount; ++c)
                outline.push_back(glm::dvec3(b.mesh.vertices[b.mesh.patches[j].corners[c]]));
            const double f = pointToPolygon(eye, glm::dvec3(sender.normal), outline);
            error += std::abs(double(row[j]) - f);
            exact += f;
        }
        return error / exact;
    };
    for (uint32_t k : {64u, 128u, 256u}) {
        const size_t patches = size_t(k) * k + 1;
        const double fixed = tileError(k, 128), fitted = tileError(k, hemicubeForPatches(128, patches));
        std::printf("%zu tiles: mean |error| / mean factor %.3f at 128, %.3f at %u\n", patches - 1, fixed, fitted,
                    hemicubeForPatches(128, patches));
        EXPECT_LT(fitted, 0.05) << k;
        if (k == 256) EXPECT_GT(fixed, 5.0 * fitted);
    }
}

TEST(Hemicube, DISABLED_Speed) {
    MeshBuilder b;
    b.box(18);  // 1944 patches
    HemicubeCpu hemicube(b.mesh, {128});
    const auto start = std::chrono::steady_clock::now();
    const std::vector<float> f = hemicube.formFactorMatrix();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%zu patches, N = 128: %.2f s\n", b.mesh.size(), seconds);
    EXPECT_FALSE(f.empty());
}

}  // namespace
}  // namespace luz
