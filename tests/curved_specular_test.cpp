// Extended form factors through curved mirrors and glass (radiosity/form_factors/specular_paths.h; Sillion &
// Puech 1989) reflect and refract about the glTF NORMALs interpolated over each facet (shading
// normals, Phong 1975; raytrace/shading_normals.h), with the ray pass's guard. Physics checked: a
// faceted mirror sphere with its exact NORMALs sends each wall patch's hemicube to the walls as the
// analytic sphere does (per receiving patch), and as its flat facets do without them; a lossless
// glass sphere with NORMALs in the closed furnace keeps B = E / (1 - rho) on every wall, and no
// progressive shot through it delivers more than it sends.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "raytrace/accel/accel.h"
#include "scene/gltf_loader.h"
#include "scene/materials.h"
#include "support/gltf_writer.h"
#include "support/mirror_box.h"
#include "support/test_support.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

// The closed unit box (material 0: diffuse walls, rho 0.5, E = 1) around a sphere (material 1,
// here a lossless mirror; callers may replace it), meshed with 25 cm wall patches.
struct SphereBox {
    Scene scene;
    PatchMesh mesh;
    bool sphere(uint32_t patch) const { return mesh.patches[patch].material == 1; }
};
constexpr glm::vec3 kCentre{0.5f, 0.5f, 0.5f};
constexpr float kRadius = 0.25f;

SphereBox sphereBox(const std::string& name, bool withNormals, float patchSize) {
    test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    walls.emissive = glm::vec3(float(1.0 / kPi));  // E = pi L_e = 1
    test::GltfMesh sphere = test::uvSphere(kCentre, kRadius, 16, 32, withNormals);
    sphere.baseColor = glm::vec3(1.0f);
    sphere.metallic = 1.0f;
    sphere.roughness = 0.0f;
    const auto path = test::scratchDir(name) / "scene.gltf";
    test::writeFile(path, test::gltfScene({walls, sphere}, test::GltfCamera{{0.5f, 0.5f, 0.05f}, kCentre, 1.2f}));
    SphereBox b;
    b.scene = loadScene(path);
    MeshingOptions meshing;
    meshing.patchSize = patchSize;
    b.mesh = meshScene(b.scene, meshing);
    return b;
}

// The walls' triangles (sphere left out) and the patch of each.
struct Walls {
    std::unique_ptr<RayCaster> caster;
    std::vector<uint32_t> patch;
};
Walls wallCaster(const SphereBox& b) {
    Walls w;
    TriangleSoup soup;
    const std::vector<uint32_t> indices = b.mesh.triangleIndices(), patches = b.mesh.trianglePatches();
    for (size_t t = 0; t < patches.size(); ++t) {
        if (b.sphere(patches[t])) continue;
        for (int k = 0; k < 3; ++k) soup.corners.push_back(b.mesh.vertices[indices[3 * t + k]]);
        w.patch.push_back(patches[t]);
    }
    soup.flags.assign(w.patch.size(), 0u);
    w.caster = std::make_unique<RayCaster>(std::move(soup), Accel::bvh);
    return w;
}

// The part of F_ij through the analytic mirror sphere (kCentre, kRadius), from patch i's centre:
// the cosine-weighted hemisphere sampled k x k (stratified, the cell centres of a square mapped
// by Malley's method), each ray that meets the sphere reflected about its exact normal and followed
// to the wall patch it lands on. A convex mirror is met once; nothing else stands in the box.
std::vector<double> analyticThroughSphere(const SphereBox& b, const Walls& walls, uint32_t i, int k) {
    std::vector<double> f(b.mesh.size(), 0.0);
    const Patch& p = b.mesh.patches[i];
    const glm::dvec3 origin(p.centre), n(p.normal), c(kCentre);
    const glm::dvec3 t = glm::normalize(glm::cross(std::abs(n.x) > 0.5 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0), n));
    const glm::dvec3 s = glm::cross(n, t);
    const double r2 = double(kRadius) * kRadius, share = 1.0 / (double(k) * k);
    RayCounters counters;
    for (int a = 0; a < k; ++a)
        for (int q = 0; q < k; ++q) {
            const double u1 = (a + 0.5) / k, u2 = (q + 0.5) / k;
            const double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
            const glm::dvec3 d = r * std::cos(phi) * t + r * std::sin(phi) * s + std::sqrt(1.0 - u1) * n;
            const glm::dvec3 oc = origin - c;
            const double half = glm::dot(oc, d), disc = half * half - (glm::dot(oc, oc) - r2);
            if (disc <= 0.0) continue;
            const double dist = -half - std::sqrt(disc);
            if (dist <= 0.0) continue;
            const glm::dvec3 hit = origin + dist * d, normal = (hit - c) / double(kRadius);
            const glm::dvec3 out = d - 2.0 * glm::dot(d, normal) * normal;
            const RayHit h = walls.caster->closestHit(Ray{glm::vec3(hit), glm::vec3(out), 1e-6f, kRayInfinity}, counters);
            if (h.hit()) f[walls.patch[h.triangle]] += share;
        }
    return f;
}

struct SphereRows {
    double l1 = 0.0;        // sum over rows and receivers of |hemicube - analytic|, over the analytic sum
    double totalRatio = 0;  // hemicube's through-sphere total over the analytic's
};

// Every sixth wall patch's row through the sphere against the analytic sphere's.
SphereRows compareWithAnalyticSphere(const SphereBox& b) {
    HemicubeSettings settings;
    settings.resolution = 512;
    SpecularPathOptions options;
    options.blockCells = 1;
    const HemicubeCpu hemicube(b.mesh, settings, makeSpecularPaths(b.scene, b.mesh, options));
    EXPECT_NE(hemicube.specularPaths(), nullptr);
    const Walls walls = wallCaster(b);
    const size_t n = b.mesh.size();
    std::vector<float> row(n), cover(n), through(n);
    double diff = 0.0, analyticSum = 0.0, measuredSum = 0.0;
    for (uint32_t i = 0; i < n; i += 6) {
        if (b.sphere(i)) continue;
        ExtendedRowParts parts{through};
        hemicube.formFactorRow(i, row, cover, parts);
        const std::vector<double> analytic = analyticThroughSphere(b, walls, i, 1024);
        for (uint32_t j = 0; j < n; ++j) {
            diff += std::abs(double(through[j]) - analytic[j]);
            analyticSum += analytic[j];
            measuredSum += through[j];
        }
    }
    return {diff / analyticSum, measuredSum / analyticSum};
}

// The faceted mirror sphere (16 x 32 facets, 25 cm radius, in the middle of the 1 m box; walls of
// 25 cm patches) against the analytic sphere, over every sixth wall patch's row.
// - With NORMALs: the mirror ray is within a^2 of the sphere's for facets of angular size a = pi/16
//   (shading_normals_test: 0.039 rad, measured 0.024), which moves a landing point by at most
//   1.5 cm at the 0.25-0.6 m from sphere to wall, of a 25 cm patch; the hemicube (N = 512, a ray a
//   cell) and the analytic quadrature (1024^2 rays, some 1 800 a receiver) each add a few percent
//   per receiver, partly cancelling in the sum. Measured 1.8 % summed per-receiver error; bound 6 %.
// - Without: each flat facet reflects the room about its own plane, up to a = 0.2 rad off the
//   sphere's ray (measured 0.26 rad), 5-15 cm on the walls. Measured 23.8 %; at least 12 % required.
// - Both pass on the same total, what the faceted sphere's silhouette covers: a polygon inscribed in
//   the sphere, 0.6-1.3 % smaller than its disc for 32 slices and 16 stacks (sin x / x of a facet),
//   plus the hemicube's outline error. Measured 0.992 both; bound 2 %.
TEST(CurvedMirror, ExtendedRowsReflectAsTheAnalyticSphereWithNormalsAndAsFacetsWithout) {
    const SphereBox smooth = sphereBox("CurvedMirrorSmooth", true, 0.25f);
    const SphereBox flat = sphereBox("CurvedMirrorFlat", false, 0.25f);
    ASSERT_TRUE(makeSpecularPaths(smooth.scene, smooth.mesh, {})->hasShadingNormals());
    ASSERT_FALSE(makeSpecularPaths(flat.scene, flat.mesh, {})->hasShadingNormals());
    const SphereRows s = compareWithAnalyticSphere(smooth), f = compareWithAnalyticSphere(flat);
    std::printf("mirror sphere against the analytic sphere: with NORMAL per-receiver error %.4f (total ratio %.4f), "
                "flat %.4f (total ratio %.4f)\n", s.l1, s.totalRatio, f.l1, f.totalRatio);
    EXPECT_LT(s.l1, 0.06) << "with NORMAL";
    EXPECT_GT(f.l1, 0.12) << "flat facets";
    EXPECT_NEAR(s.totalRatio, 1.0, 0.02);
    EXPECT_NEAR(f.totalRatio, 1.0, 0.02);
}

// A lossless clear glass sphere (ior 1.5, 16 x 32 facets with NORMALs) in the closed furnace
// (walls E = 1, rho = 0.5): at every crossing the Fresnel split about the shading normal adds to 1
// (total internal reflection keeps all), the guard falls back to the facet's own split, and
// every path that enters the sphere leaves it (reciprocity holds for air-to-air paths), so each
// diffuse wall reads E / (1 - rho) = 2 with the gathering and the progressive solvers (1 %:
// --min-weight 0.01's cut and the progressive shots' tolerance, as for the glass slab in
// extended_form_factor_test.cpp), and no shot delivers more than it sends (1e-5: float factors).
TEST(CurvedGlass, GlassSphereWithNormalsKeepsTheFurnaceAndShotsConserveEnergy) {
    SphereBox b = sphereBox("CurvedGlassFurnace", true, 0.25f);
    b.scene.materials.at(1) = mapMaterial(test::clearGlass());
    SpecularPathOptions deep;
    deep.maxDepth = kMaxSpecularDepth;  // light trapped by total internal reflection is followed out
    const auto paths = makeSpecularPaths(b.scene, b.mesh, deep);
    ASSERT_NE(paths, nullptr);
    ASSERT_TRUE(paths->hasShadingNormals());

    HemicubeSettings hemicubeSettings;
    hemicubeSettings.resolution = 64;
    const HemicubeCpu hemicube(b.mesh, hemicubeSettings, paths);
    const FormFactorRowFn rows = shootingRowFn(b.mesh, hemicube);
    std::vector<float> row(b.mesh.size());
    double worst = 0.0;
    for (uint32_t i = 0; i < b.mesh.size(); ++i) {
        if (b.sphere(i)) continue;
        rows(i, row);
        double delivered = 0.0;
        for (uint32_t j = 0; j < b.mesh.size(); ++j) delivered += double(row[j]) * b.mesh.patches[j].area;
        worst = std::max(worst, delivered / b.mesh.patches[i].area);
    }
    EXPECT_LE(worst, 1.0 + 1e-5) << "a shot through the glass sphere delivers more than it sends";

    for (Solver solver : {Solver::jacobi, Solver::progressive}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 64;
        settings.solve.tolerance = 1e-5;
        settings.specular.maxDepth = kMaxSpecularDepth;
        const RadiositySolution s = solveRadiosityCpu(b.scene, b.mesh, settings);
        double lo = 1e9, hi = 0.0;
        for (uint32_t i = 0; i < b.mesh.size(); ++i) {
            if (b.sphere(i)) continue;
            lo = std::min(lo, s.result.radiosity[i].x);
            hi = std::max(hi, s.result.radiosity[i].x);
        }
        std::printf("glass sphere with NORMALs, %s: diffuse walls read %.5f .. %.5f; worst shot %.6f of its power\n",
                    solverName(solver), lo, hi, worst);
        EXPECT_NEAR(lo, 2.0, 0.02) << solverName(solver);
        EXPECT_NEAR(hi, 2.0, 0.02) << solverName(solver);
    }
}

}  // namespace
}  // namespace luz
