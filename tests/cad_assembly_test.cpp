// CAD assemblies within the patch budget (radiosity/mesh/clustering.h): a generated assembly of ~300
// separate parts (tests/support/cad_assembly.h) meshes into a patch count within 10 % of the
// budget; clustering keeps every polygon in exactly one patch, the area, and its rules (one
// material class, normal cone, extent); and a furnace built on the clustered assembly reads
// B = E / (1 - rho) on every patch.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numbers>

#include "radiosity/mesh/clustering.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/solvers.h"
#include "support/cad_assembly.h"
#include "view/live_solver.h"
#include "support/scene_area.h"

namespace luz {
namespace {

glm::dvec3 areaVector(const PatchMesh& mesh, const PatchPolygon& p) {
    glm::dvec3 c(0.0);
    const glm::dvec3 a(mesh.vertices[p.corners[0]]);
    for (uint32_t k = 1; k + 1 < p.cornerCount; ++k)
        c += 0.5 * glm::cross(glm::dvec3(mesh.vertices[p.corners[k]]) - a, glm::dvec3(mesh.vertices[p.corners[k + 1]]) - a);
    return c;
}

using PolygonKey = std::array<uint32_t, 5>;
PolygonKey keyOf(const PatchPolygon& p) { return {p.corners[0], p.corners[1], p.corners[2], p.corners[3], p.cornerCount}; }

// The full-size assembly: 312 parts, about 30 000 triangles, more separate surfaces than 2000.
const test::CadAssembly& fullAssembly() {
    static const test::CadAssembly a = test::cadAssembly();
    return a;
}

TEST(CadAssembly, TheGeneratorMakesHundredsOfPartsAndTensOfThousandsOfTriangles) {
    const test::CadAssembly& a = fullAssembly();
    EXPECT_GE(a.parts.size(), 300u);
    EXPECT_GE(a.triangleCount(), 25000u);
    EXPECT_LE(a.triangleCount(), 40000u);
    // Deterministic: the same seed gives the same parts, another seed others.
    const test::CadAssembly b = test::cadAssembly();
    ASSERT_EQ(a.parts.size(), b.parts.size());
    for (size_t i = 0; i < a.parts.size(); ++i) ASSERT_EQ(a.parts[i].positions, b.parts[i].positions);
    test::CadAssemblyOptions o;
    o.seed = 2;
    EXPECT_NE(test::cadAssembly(o).parts[10].positions, a.parts[10].positions);
}

// The budget is met within 10 % at a few budgets, lit (room) and unlit (open), contacts resolved
// (a smaller assembly: contacts.cpp takes 30 s on the full one, see docs/cad_assemblies.md).
TEST(CadAssembly, PatchCountIsWithinTenPercentOfTheBudget) {
    for (const bool lit : {true, false}) {
        test::CadAssemblyOptions ao = test::smallCadAssemblyOptions();
        ao.lit = lit;
        const Scene scene = test::cadScene(test::cadAssembly(ao));
        // Without clustering the floor of one patch per surface is above these budgets.
        MeshingOptions coarse;
        coarse.patchSize = 1e3f;
        coarse.resolveContacts = false;
        ASSERT_GT(meshScene(scene, coarse).size(), 600u);
        for (const uint32_t budget : {200u, 500u}) {
            MeshingOptions o;
            o.maxPatches = budget;
            const PatchMesh mesh = meshScene(scene, o);
            EXPECT_LE(mesh.size(), budget * 11 / 10) << (lit ? "lit" : "unlit");
            EXPECT_GE(mesh.size(), budget * 9 / 10) << (lit ? "lit" : "unlit");
            EXPECT_GT(mesh.clustering.clusters, 0u);
        }
    }
    // The full assembly (312 parts, 30 000 triangles) at the default budget, contacts off.
    MeshingOptions o;
    o.resolveContacts = false;
    const PatchMesh mesh = meshScene(test::cadScene(fullAssembly()), o);
    EXPECT_LE(mesh.size(), 2200u);
    EXPECT_GE(mesh.size(), 1800u);
}

// Clustering a mesh directly: every polygon of the input lands in exactly one patch, the area of
// each material class is kept, and each cluster keeps its rules.
TEST(CadAssembly, ClustersKeepEveryPolygonTheAreaAndTheirRules) {
    const Scene scene = test::cadScene(fullAssembly());
    MeshingOptions o;
    o.patchSize = float(std::sqrt(test::sceneTriangleArea(scene) / 2000.0));
    o.resolveContacts = false;  // so the input area is what the clusters must keep
    const PatchMesh before = meshScene(scene, o);
    ASSERT_GT(before.size(), 3000u);
    PatchMesh after = before;
    ClusteringSettings settings;
    settings.targetPatches = 2000;
    settings.maxExtent = 4.0f * o.patchSize;
    const ClusteringReport report = clusterPatches(scene, after, settings);
    EXPECT_EQ(after.size(), 2000u);
    EXPECT_EQ(report.patchesBefore, before.size());
    EXPECT_EQ(after.vertices, before.vertices);

    std::map<PolygonKey, uint32_t> origin;  // polygon -> its patch before clustering
    for (const PatchPolygon& p : before.polygons()) ASSERT_TRUE(origin.emplace(keyOf(p), p.patch).second);
    std::map<PolygonKey, int> seen;
    // The rules kept: the settings', or relaxed within their bounds where the target needed it.
    EXPECT_GE(report.coneDegrees, settings.coneDegrees);
    EXPECT_LE(report.coneDegrees, 60.0f);
    EXPECT_LE(report.maxExtent, settings.maxExtent * 1.5f * 1.5f * 1.5f * 1.5f * 1.0001f);
    const double cosCone = std::cos(glm::radians(double(report.coneDegrees)));
    size_t multiMaterialBefore = 0;
    for (uint32_t i = 0; i < after.size(); ++i) {
        const Patch& patch = after.patches[i];
        glm::dvec3 sum(0.0), lo(1e30), hi(-1e30);
        double area = 0.0;
        bool onAPolygon = false;
        std::vector<uint32_t> members;
        for (uint32_t k = 0; k < patch.polygonCount(); ++k) {
            const PatchPolygon p = after.polygon(i, k);
            ASSERT_EQ(p.patch, i);
            ++seen[keyOf(p)];
            const auto it = origin.find(keyOf(p));
            ASSERT_NE(it, origin.end()) << "patch " << i << " has a polygon the input did not";
            members.push_back(it->second);
            const Patch& from = before.patches[it->second];
            // One material class; emitters only with emitters.
            EXPECT_TRUE(sameMaterialClass(scene.materials[from.material], scene.materials[patch.material])) << "patch " << i;
            EXPECT_EQ(scene.materials[from.material].emits(), scene.materials[patch.material].emits());
            if (from.material != patch.material) ++multiMaterialBefore;
            const glm::dvec3 v = areaVector(after, p);
            sum += v;
            area += glm::length(v);
            // Normal cone: each polygon within the cone of the cluster's (mean) normal.
            EXPECT_GE(glm::dot(glm::normalize(v), glm::dvec3(patch.normal)), cosCone - 1e-5) << "patch " << i;
            for (uint32_t c = 0; c < p.cornerCount; ++c) {
                lo = glm::min(lo, glm::dvec3(after.vertices[p.corners[c]]));
                hi = glm::max(hi, glm::dvec3(after.vertices[p.corners[c]]));
            }
            for (uint32_t t = 1; t + 1 < p.cornerCount; ++t) {
                const glm::dvec3 q = closestPointOnTriangle(glm::dvec3(patch.centre), glm::dvec3(after.vertices[p.corners[0]]),
                                                            glm::dvec3(after.vertices[p.corners[t]]),
                                                            glm::dvec3(after.vertices[p.corners[t + 1]]));
                onAPolygon = onAPolygon || glm::length(q - glm::dvec3(patch.centre)) < 1e-5;
            }
        }
        // Proximity: within the extent bound. Normal: the area-weighted mean. Area: the sum.
        EXPECT_LE(glm::length(hi - lo), double(report.maxExtent) * (1.0 + 1e-6)) << "patch " << i;
        EXPECT_NEAR(glm::length(glm::normalize(sum) - glm::dvec3(patch.normal)), 0.0, 1e-4) << "patch " << i;
        EXPECT_NEAR(patch.area, area, 1e-4 * area) << "patch " << i;
        EXPECT_TRUE(onAPolygon) << "patch " << i << ": its centre is not on one of its polygons";
        // A cluster takes whole patches: all of a member's polygons are here.
        std::sort(members.begin(), members.end());
        members.erase(std::unique(members.begin(), members.end()), members.end());
        size_t polygons = 0;
        for (uint32_t m : members) polygons += before.patches[m].polygonCount();
        EXPECT_EQ(polygons, patch.polygonCount()) << "patch " << i;
    }
    EXPECT_EQ(seen.size(), origin.size());
    for (const auto& [key, count] : seen) ASSERT_EQ(count, 1);
    EXPECT_GT(multiMaterialBefore, 0u) << "no cluster spans parts (each part has a material of its own)";
    double total = 0.0, expected = 0.0;
    for (const Patch& p : after.patches) total += p.area;
    for (const Patch& p : before.patches) expected += p.area;
    EXPECT_NEAR(total, expected, 1e-5 * expected);
    EXPECT_NEAR(total, test::sceneTriangleArea(scene), 1e-4 * total);  // no contacts resolved: the input's area
}

// Furnace on a clustered assembly: every surface (room, light and parts) emits pi L_e and
// reflects rho in the closed room. Then B = pi L_e / (1 - rho) on every patch exactly where every
// row of F sums to 1; patch i is off by about rho (1 - sum_j F_ij) B / (1 - rho). A cluster's
// hemicube sits on one member along the mean normal (clustering.h), so where members face up to
// the cone's angle from it, or its eye lies in a crevice between parts, some cells see backs
// (absorbed) and its row falls short. Measured (this seed): the area-weighted mean 0.6 % low, of
// which the light panel's top (pressed against the ceiling, which contacts.cpp keeps: its eye
// is above the ceiling, 0.8 % of the area at B = E) is 0.4 %; about 1 patch in 6 is more than
// 3 % low, nearly all tiny ones (bolts sunk into blocks, 1e-4 m^2). Asserted: the area-weighted
// mean within 1 %, and 95 % of the area within 3 % (a row short by 3 % at rho = 0.5), so a
// cluster rule that lets large clusters look into their parts fails.
TEST(CadAssembly, FurnaceOnAClusteredAssemblyReadsEOverOneMinusRho) {
    const double rho = 0.5;
    const Scene scene = test::cadFurnace(test::smallCadAssembly(), float(rho), 1.0f);
    MeshingOptions o;
    o.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, o);
    ASSERT_LE(mesh.size(), 300u);
    ASSERT_GE(mesh.size(), 270u);
    ASSERT_GT(mesh.clustering.clusters, 50u);
    HemicubeSettings h;
    h.resolution = 64;
    const HemicubeCpu hc(mesh, h);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    const FormFactorMatrix F{uint32_t(mesh.size()), hc.formFactorMatrix()};
    SolveOptions so;
    so.tolerance = 1e-7;
    so.maxIterations = 100000;
    const SolveResult r = solveJacobi(F, problem, so);
    ASSERT_TRUE(r.converged) << r.message;
    const double expected = std::numbers::pi / (1.0 - rho);
    double weighted = 0.0, area = 0.0, worst = 0.0, areaWithin = 0.0;
    size_t outside = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        EXPECT_LE(r.radiosity[i].x, expected * (1.0 + 1e-3)) << "patch " << i;  // no row above 1
        const double off = std::abs(r.radiosity[i].x / expected - 1.0);
        worst = std::max(worst, off);
        weighted += r.radiosity[i].x * mesh.patches[i].area;
        area += mesh.patches[i].area;
        if (off <= 0.03) areaWithin += mesh.patches[i].area;
        else ++outside;
    }
    std::printf("furnace: %zu patches, %zu clusters, worst patch %.4f off, %zu patches beyond 3 %% (%.4f of the area), "
                "area-weighted mean %.5f of E/(1-rho)\n",
                mesh.size(), mesh.clustering.clusters, worst, outside, 1.0 - areaWithin / area, weighted / area / expected);
    EXPECT_NEAR(weighted / area, expected, 0.01 * expected);
    EXPECT_GE(areaWithin / area, 0.95);
}

// The window on an all-emitting CAD assembly (ShotEnergyGpu.CadFurnaceStaysWithinItsBoundOnBothDevices
// says why it is hostile): its progressive solve takes the column bound as luz render's does, so
// it finishes within the physical bound (its check throws, and the window would close with exit 1,
// before: the highest patch read 1.87 times E / (1 - rho)), and within 1e-3 of it.
TEST(CadAssembly, TheWindowsSolveOfItsFurnaceStaysWithinItsBound) {
    const double rho = 0.5;
    const Scene scene = test::cadFurnace(test::smallCadAssembly(), float(rho), 1.0f);
    MeshingOptions m;
    m.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, m);
    view::LiveSolverSettings settings;
    settings.hemicube = 64;
    settings.solve.tolerance = 1e-5;
    settings.specular.maxDepth = 0;
    view::LiveSolver live(scene, mesh, settings);
    for (int slice = 0; slice < 100000 && !live.done(); ++slice) live.step(std::chrono::milliseconds(2));
    ASSERT_TRUE(live.done());
    EXPECT_TRUE(live.boundsChecked());
    EXPECT_GT(live.stats().receiversAboveHemisphere, 10u);
    double highest = 0.0;
    for (const glm::dvec3& b : live.radiosity()) highest = std::max(highest, b.x);
    EXPECT_LE(highest, std::numbers::pi / (1.0 - rho) * (1.0 + 1e-3));
}

}  // namespace
}  // namespace luz
