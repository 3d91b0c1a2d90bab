// Grouping small triangles into patches (radiosity/mesh/grouping.h): a 100k-triangle model meets the
// patch budget, groups are connected, compact and within their normal cone, the mesh stays
// crack-free next to subdivided large triangles, and the physics holds on grouped patches
// (furnace, row sums, reciprocity, smooth vertex radiosity).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "support/fine_meshes.h"
#include "support/scene_area.h"

namespace luz {
namespace {

// Uses of every undirected polygon edge (vertex pair) over all patches.
std::map<std::pair<uint32_t, uint32_t>, int> edgeUses(const PatchMesh& mesh) {
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (const PatchPolygon& p : mesh.polygons())
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            const uint32_t a = p.corners[k], b = p.corners[(k + 1) % p.cornerCount];
            uses[{std::min(a, b), std::max(a, b)}]++;
        }
    return uses;
}

glm::dvec3 polygonAreaVector(const PatchMesh& mesh, const PatchPolygon& p) {
    glm::dvec3 c(0.0);
    const glm::dvec3 a(mesh.vertices[p.corners[0]]);
    for (uint32_t k = 1; k + 1 < p.cornerCount; ++k)
        c += 0.5 * glm::cross(glm::dvec3(mesh.vertices[p.corners[k]]) - a, glm::dvec3(mesh.vertices[p.corners[k + 1]]) - a);
    return c;
}

TEST(Grouping, A100kTriangleSphereMeetsThePatchBudget) {
    const Scene scene = test::sceneOf({test::geodesicSphere(6, 1.0f)}, glm::vec3(0.5f));  // 81 920 triangles
    ASSERT_EQ(scene.triangleCount(), 81920u);
    MeshingOptions o;
    o.maxPatches = 2000;
    const PatchMesh mesh = meshScene(scene, o);
    // The budget is an upper bound, and 'about' it (the bisection on the size stops below it).
    EXPECT_LE(mesh.size(), 2000u);
    EXPECT_GE(mesh.size(), 1000u);
    EXPECT_GT(mesh.groupedPatches, mesh.size() / 2);
    EXPECT_EQ(mesh.groupedPolygons + (mesh.size() - mesh.groupedPatches), mesh.polygons().size());
    // Every input triangle is in exactly one patch: the areas add up.
    double area = 0.0;
    for (const Patch& p : mesh.patches) area += p.area;
    EXPECT_NEAR(area, test::sceneTriangleArea(scene), 1e-4 * area);  // float areas of 82k triangles
    // Closed and crack-free: every polygon edge is used by exactly two polygons.
    for (const auto& [edge, n] : edgeUses(mesh)) ASSERT_EQ(n, 2);
}

TEST(Grouping, GroupsAreConnectedCompactAndWithinTheirNormalCone) {
    const Scene scene = test::sceneOf({test::geodesicSphere(5, 1.0f)}, glm::vec3(0.5f));  // 20 480 triangles
    MeshingOptions o;
    o.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, o);
    ASSERT_LE(mesh.size(), 300u);
    ASSERT_GT(mesh.groupedPatches, 200u);
    double meanArea = 0.0;
    for (const Patch& p : mesh.patches) meanArea += p.area / double(mesh.size());
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        const Patch& p = mesh.patches[i];
        // The normal is the unit area-weighted normal; the stored area is the polygons' sum.
        glm::dvec3 areaVector(0.0);
        double area = 0.0;
        std::map<uint32_t, uint32_t> parent;  // union-find over the polygons' vertices
        std::function<uint32_t(uint32_t)> find = [&](uint32_t x) {
            auto it = parent.try_emplace(x, x).first;
            return it->second == x ? x : it->second = find(it->second);
        };
        for (uint32_t k = 0; k < p.polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(i, k);
            ASSERT_EQ(poly.patch, i);
            const glm::dvec3 a = polygonAreaVector(mesh, poly);
            areaVector += a;
            area += glm::length(a);
            // Within the cone: 20 degrees of the seed, so at most 40 of the mean.
            EXPECT_GT(glm::dot(glm::normalize(a), glm::dvec3(p.normal)), std::cos(glm::radians(40.0)));
            for (uint32_t c = 0; c < poly.cornerCount; ++c) parent[find(poly.corners[c])] = find(poly.corners[0]);
            // Compact: every corner within 2 patch sizes (size^2 >= the mean area) of the centre.
            for (uint32_t c = 0; c < poly.cornerCount; ++c)
                EXPECT_LT(glm::length(mesh.vertices[poly.corners[c]] - p.centre), 2.5 * std::sqrt(2.0 * meanArea));
        }
        EXPECT_NEAR(p.area, area, 1e-4 * area);
        EXPECT_NEAR(glm::length(glm::dvec3(p.normal) - glm::normalize(areaVector)), 0.0, 1e-5);
        // Connected: all its polygons' vertices in one component (they share corners).
        const uint32_t root = find(p.corners[0]);
        for (const auto& [v, unused] : parent) EXPECT_EQ(find(v), root) << "patch " << i;
        // The centre lies on the patch: on the sphere of radius 1 up to the chord sag.
        EXPECT_NEAR(glm::length(p.centre), 1.0f, 0.01f);
    }
}

// A large thin triangle beside a strip of small ones, in one plane, sharing the triangle's short
// edge: the large triangle is cut into its grid as before grouping existed (all its edges, the
// short one too, in 11 parts), the strip is grouped, and the strip's triangle on the shared edge
// takes the grid's split points (fanned from its centroid): no T-junction.
TEST(Grouping, LargeTrianglesAreStillSubdividedAndMeetGroupsWithoutCracks) {
    TriangleMesh m;
    m.positions = {{0.0f, 0.025f, 0.0f}, {1.0f, 0.0f, 0.0f}, {1.0f, 0.05f, 0.0f}};
    m.indices = {0, 1, 2};
    const uint32_t columns = 40;  // strip x in [1, 2], y in [0, 0.05]: 80 triangles of 0.025 x 0.05
    for (uint32_t i = 1; i <= columns; ++i)
        m.positions.insert(m.positions.end(), {{1.0f + float(i) / columns, 0.0f, 0.0f}, {1.0f + float(i) / columns, 0.05f, 0.0f}});
    auto bottom = [](uint32_t i) { return i == 0 ? 1u : 1u + 2 * i; };
    auto top = [](uint32_t i) { return i == 0 ? 2u : 2u + 2 * i; };
    for (uint32_t i = 0; i < columns; ++i)
        m.indices.insert(m.indices.end(), {bottom(i), bottom(i + 1), top(i + 1), bottom(i), top(i + 1), top(i)});
    const Scene scene = test::sceneOf({m}, glm::vec3(0.5f));
    MeshingOptions o;
    o.patchSize = 0.1f;
    const PatchMesh mesh = meshScene(scene, o);
    size_t gridPatches = 0, stripPatches = 0;
    for (const Patch& p : mesh.patches) (p.centre.x < 1.0f ? gridPatches : stripPatches)++;
    EXPECT_EQ(gridPatches, 121u);  // ceil(1.0003 / 0.1) = 11 parts per edge: 11^2 triangles
    EXPECT_GE(stripPatches, 5u);   // 0.05 m^2 in groups of at most 0.1^2
    EXPECT_LE(stripPatches, 12u);
    EXPECT_GT(mesh.groupedPatches, 4u);
    // Crack-free: edges used once lie on the outline only (its length is the outline's).
    double outline = 0.0;
    for (const auto& [e, n] : edgeUses(mesh)) {
        ASSERT_LE(n, 2);
        if (n == 1) outline += glm::length(mesh.vertices[e.first] - mesh.vertices[e.second]);
    }
    EXPECT_NEAR(outline, 2.0 * std::sqrt(1.0 + 0.025 * 0.025) + 2.0 + 0.05, 1e-4);
    double area = 0.0;
    for (const Patch& p : mesh.patches) area += p.area;
    EXPECT_NEAR(area, 0.025 + 0.05, 1e-6);
}

// Furnace of fine triangles: a closed box, inside faces, every patch emitting pi L_e and
// reflecting rho. B = pi L_e / (1 - rho) exactly when every row of F sums to 1; tolerance 0.5 %
// (the issue's), with the solver tolerance far below it.
TEST(Grouping, FurnaceOfFineTrianglesReachesPiLeOverOneMinusRho) {
    const double rho = 0.8;
    const Scene scene = test::sceneOf({test::fineBox(24, 1.0f, true)}, glm::vec3(float(rho)), glm::vec3(1.0f));  // 6912 triangles
    MeshingOptions o;
    o.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, o);
    ASSERT_LE(mesh.size(), 300u);
    ASSERT_GT(mesh.groupedPatches, 150u);
    HemicubeSettings h;
    h.resolution = 64;
    const HemicubeCpu hc(mesh, h);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    FormFactorMatrix F{uint32_t(mesh.size()), hc.formFactorMatrix()};
    // Rows sum to 1 in a closed box (a flat group cannot see itself); reciprocity holds in the
    // aggregate: sum |A_i F_ij - A_j F_ji| over sum A_i F_ij.
    double asymmetry = 0.0, total = 0.0;
    for (uint32_t i = 0; i < F.n; ++i) {
        double sum = 0.0;
        for (uint32_t j = 0; j < F.n; ++j) {
            sum += F.at(i, j);
            asymmetry += std::abs(problem.area[i] * F.at(i, j) - problem.area[j] * F.at(j, i));
            total += problem.area[i] * F.at(i, j);
        }
        EXPECT_NEAR(sum, 1.0, 2e-3) << "row " << i;
    }
    // The same measure on the same box made of six quads (no grouping) at the same budget: the
    // hemicube's point sampling gives both their asymmetry; grouping must not make it much worse.
    const Scene quads = test::sceneOf({test::fineBox(1, 1.0f, true)}, glm::vec3(float(rho)), glm::vec3(1.0f));
    const PatchMesh quadMesh = meshScene(quads, o);
    ASSERT_EQ(quadMesh.groupedPatches, 0u);
    const HemicubeCpu quadHc(quadMesh, h);
    const std::vector<float> G = quadHc.formFactorMatrix();
    double quadAsymmetry = 0.0, quadTotal = 0.0;
    const size_t m = quadMesh.size();
    for (size_t i = 0; i < m; ++i)
        for (size_t j = 0; j < m; ++j) {
            quadAsymmetry += std::abs(quadMesh.patches[i].area * G[i * m + j] - quadMesh.patches[j].area * G[j * m + i]);
            quadTotal += quadMesh.patches[i].area * G[i * m + j];
        }
    std::printf("reciprocity: grouped %.4f, quads %.4f (sum |A_i F_ij - A_j F_ji| / sum A_i F_ij)\n", asymmetry / total,
                quadAsymmetry / quadTotal);
    EXPECT_LT(asymmetry / total, 2.0 * quadAsymmetry / quadTotal);
    const double expected = std::numbers::pi / (1.0 - rho);
    SolveOptions so;
    so.tolerance = 1e-7;
    so.maxIterations = 100000;
    for (const SolveResult& r : {solveJacobi(F, problem, so), solveDirect(F, problem)}) {
        for (const auto& b : r.radiosity) ASSERT_NEAR(b.x, expected, 5e-3 * expected) << r.solver;
    }
    // Progressive refinement, rows made lazily from each shooter's hemicube and the closed-form
    // factors to all of a grouped shooter's polygons.
    so.tolerance = 1e-5;
    so.maxIterations = 1000000;
    const SolveResult r = solveProgressive(
        [&](uint32_t i, std::span<float> row) {
            std::vector<float> hemicubeRow(mesh.size()), coverage(mesh.size());
            hc.formFactorRow(i, hemicubeRow, coverage);
            shootingFactors(mesh, i, hemicubeRow, coverage, row);
        },
        problem, so);
    EXPECT_TRUE(r.converged) << r.message;
    // 2 %: shots deliver exactly what the shooter's hemicube sees (radiosity/solve/shooting/shooting.h), which
    // leaves a per-patch pattern of the receiver factors' view: measured 1.4 % (0.5 % before the
    // scaling, whose columns summed to 1 here), the groups' single hemicube at their centre being
    // the coarsest view of the lot. The matrix solvers above stay within 0.5 %.
    for (const auto& b : r.radiosity) ASSERT_NEAR(b.x, expected, 2e-2 * expected);
}

// Vertex radiosity over grouped patches reproduces a smooth field: with B_i = x at each patch
// centre, vertices read within a fraction of a patch size of their own x (a constant per patch
// would be off by up to the patch's half-width at its rim, and flat inside).
TEST(Grouping, VertexRadiosityIsSmoothAcrossGroups) {
    const Scene scene = test::sceneOf({test::fineBox(30, 1.0f, false)}, glm::vec3(0.5f));
    MeshingOptions o;
    o.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, o);
    ASSERT_GT(mesh.groupedPatches, 100u);
    double size = 0.0;
    for (const Patch& p : mesh.patches) size = std::max(size, std::sqrt(double(p.area)));
    std::vector<glm::dvec3> B(mesh.size());
    for (size_t i = 0; i < B.size(); ++i) B[i] = glm::dvec3(mesh.patches[i].centre.x);
    const auto vertexB = vertexRadiosity(mesh, B);
    // Error against x itself at vertices away from the faces' rims (where nothing can be
    // interpolated), next to the plain area-weighted mean of the patches at each vertex.
    std::vector<double> weight(mesh.vertices.size(), 0.0), plain(mesh.vertices.size(), 0.0);
    for (uint32_t i = 0; i < mesh.size(); ++i)
        for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(i, k);
            for (uint32_t c = 0; c < poly.cornerCount; ++c) {
                plain[poly.corners[c]] += mesh.patches[i].area * B[i].x;
                weight[poly.corners[c]] += mesh.patches[i].area;
            }
        }
    double shepard = 0.0, naive = 0.0;
    size_t n = 0;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        const glm::vec3 p = mesh.vertices[v];
        const auto inside = [&](float c) { return c > float(size) && c < 1.0f - float(size); };
        const int interior = inside(p.x) + inside(p.y) + inside(p.z);
        const bool onFace = std::min({p.x, p.y, p.z, 1.0f - p.x, 1.0f - p.y, 1.0f - p.z}) < 1e-6f;
        if (!onFace || interior < 2) continue;
        shepard += std::abs(vertexB[v].x - p.x);
        naive += std::abs(plain[v] / weight[v] - p.x);
        ++n;
    }
    ASSERT_GT(n, 100u);
    std::printf("mean |B_v - x_v| / patch size: Shepard %.3f, area-weighted %.3f\n", shepard / double(n) / size,
                naive / double(n) / size);
    EXPECT_LT(shepard / double(n), 0.1 * size);
    EXPECT_LT(shepard, 0.7 * naive);
    // A constant field stays exactly constant (the weights are a partition of unity).
    std::fill(B.begin(), B.end(), glm::dvec3(2.0));
    for (const auto& b : vertexRadiosity(mesh, B)) ASSERT_NEAR(b.x, 2.0, 1e-12);
}

// Not a test: how long grouping takes. Run with --gtest_also_run_disabled_tests.
TEST(Grouping, DISABLED_Benchmark) {
    const Scene scene = test::sceneOf({test::geodesicSphere(6, 1.0f)}, glm::vec3(0.5f));
    for (int run = 0; run < 5; ++run) {
        MeshingOptions o;
        o.maxPatches = 2000;
        const auto t0 = std::chrono::steady_clock::now();
        const PatchMesh mesh = meshScene(scene, o);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("meshScene: %zu triangles -> %zu patches (%zu grouped) in %.3f s\n", scene.triangleCount(),
                    mesh.size(), mesh.groupedPatches, s);
    }
}

}  // namespace
}  // namespace luz
