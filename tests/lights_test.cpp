// Punctual lights against physics: a small patch gets I cos(theta) / d^2, spot cones and the range
// window follow KHR_lights_punctual's falloff, occluders shadow (a half-shadowed patch gets half),
// directional lights give E cos(theta), the light buffer answers every shadow ray as the BVH does,
// and a point light in a closed box of reflectance rho gives total exitance rho 4 pi I / (1 - rho)
// with every solver.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/accel/bvh.h"
#include "raytrace/light/direct_light.h"
#include "raytrace/accel/light_buffer.h"
#include "scene/gltf_loader.h"
#include "support/patch_builder.h"
#include "support/test_support.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

// A scene of one grey material (for the occluder flags) and the given lights; geometry comes from
// a hand-built patch mesh.
Scene lightScene(std::vector<PunctualLight> lights) {
    Scene s;
    Material m;
    m.name = "grey";
    m.rho = glm::vec3(0.5f);
    s.materials.push_back(m);
    s.lights = std::move(lights);
    return s;
}

PunctualLight pointLight(glm::vec3 position, glm::vec3 intensity) {
    PunctualLight l;
    l.type = LightType::point;
    l.position = position;
    l.intensity = intensity;
    return l;
}

// A square patch of side `side` centred at c with unit normal n, as one quad patch.
void square(test::MeshBuilder& b, glm::vec3 c, glm::vec3 n, float side, uint32_t k = 1) {
    const glm::vec3 helper = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t1 = glm::normalize(glm::cross(helper, n)), t2 = glm::cross(n, t1);  // t1 x t2 = n
    b.grid(c - 0.5f * side * (t1 + t2), side * t1, side * t2, k);
}

TEST(DirectLight, SmallPatchGetsICosThetaOverDSquared) {
    // A 1 cm patch at d = 1.3 m, tilted theta = 35 degrees from the light. Over the patch cos / d^2
    // varies by O((side / d)^2) = 6e-5 at second order (first order cancels in the symmetric
    // strata), so the mean matches the centre value to 1e-4 relative; float adds ~1e-6.
    const glm::vec3 light(0.2f, 1.0f, -0.4f);
    const glm::vec3 I(2.0f, 3.0f, 0.5f);
    const float d = 1.3f, theta = float(35.0 * kPi / 180.0);
    const glm::vec3 toPatch = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
    const glm::vec3 centre = light + d * toPatch;
    // Normal at theta from the direction back to the light.
    const glm::vec3 side = glm::normalize(glm::cross(toPatch, glm::vec3(0, 0, 1)));
    const glm::vec3 normal = std::cos(theta) * -toPatch + std::sin(theta) * side;
    test::MeshBuilder b;
    square(b, centre, normal, 0.01f);
    const Scene scene = lightScene({pointLight(light, I)});
    const DirectLight direct = computeDirectLight(scene, b.mesh);
    ASSERT_EQ(direct.irradiance.size(), 1u);
    const glm::dvec3 expected = glm::dvec3(I) * std::cos(double(theta)) / (double(d) * d);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(direct.irradiance[0][c] / expected[c], 1.0, 1e-4) << c;
    EXPECT_EQ(direct.stats.shadow.shadowRays, 16u);  // 4 x 4 strata, one light
    EXPECT_EQ(direct.stats.shadow.occluded, 0u);

    // Facing away: no light and no shadow rays.
    test::MeshBuilder back;
    square(back, centre, -normal, 0.01f);
    const DirectLight away = computeDirectLight(scene, back.mesh);
    EXPECT_EQ(away.irradiance[0], glm::dvec3(0.0));
    EXPECT_EQ(away.stats.shadow.shadowRays, 0u);
}

TEST(DirectLight, SpotConeAndRangeFollowTheExtension) {
    // Small patches on a unit sphere around a spot light, facing it (cos theta = 1), at angles
    // across the cone. Expected: I s(a) / d^2 with s the extension's smooth falloff
    // clamp((cos a - cos outer) / (cos inner - cos outer), 0, 1)^2; 1e-4 relative as above.
    PunctualLight spot;
    spot.type = LightType::spot;
    spot.position = glm::vec3(0.0f, 2.0f, 0.0f);
    spot.direction = glm::vec3(0.0f, -1.0f, 0.0f);
    spot.intensity = glm::vec3(4.0f);
    spot.innerConeAngle = float(10.0 * kPi / 180.0);
    spot.outerConeAngle = float(30.0 * kPi / 180.0);
    const Scene scene = lightScene({spot});
    test::MeshBuilder b;
    const std::vector<double> anglesDeg = {0.0, 5.0, 9.0, 12.0, 20.0, 28.0, 31.0, 60.0};
    for (double a : anglesDeg) {
        const glm::vec3 dir(float(std::sin(a * kPi / 180.0)), -float(std::cos(a * kPi / 180.0)), 0.0f);
        square(b, spot.position + dir, -dir, 0.002f);
    }
    const DirectLight direct = computeDirectLight(scene, b.mesh);
    const double cosInner = std::cos(double(spot.innerConeAngle)), cosOuter = std::cos(double(spot.outerConeAngle));
    for (size_t i = 0; i < anglesDeg.size(); ++i) {
        const double s = std::clamp((std::cos(anglesDeg[i] * kPi / 180.0) - cosOuter) / (cosInner - cosOuter), 0.0, 1.0);
        const double expected = 4.0 * s * s;
        EXPECT_NEAR(direct.irradiance[i].x, expected, 1e-4 * 4.0) << anglesDeg[i] << " degrees";
    }
    EXPECT_NEAR(direct.irradiance[0].x, direct.irradiance[1].x, 1e-6);  // inside the inner cone: full
    EXPECT_GT(direct.irradiance[3].x, direct.irradiance[4].x);  // falls off between the cones...
    EXPECT_EQ(direct.irradiance[6].x, 0.0);                     // ...and is dark beyond the outer

    // Range window: E = I / d^2 * clamp(1 - (d / range)^4, 0, 1).
    PunctualLight ranged = pointLight(glm::vec3(0.0f), glm::vec3(1.0f));
    ranged.range = 2.0f;
    test::MeshBuilder r;
    float angle = 0.0f;  // each patch in its own direction, so none shadows another
    for (float d : {0.5f, 1.0f, 1.5f, 1.9f, 2.5f}) {
        const glm::vec3 dir(std::cos(angle), 0.0f, std::sin(angle));
        square(r, d * dir, -dir, 0.001f);
        angle += 0.5f;
    }
    const DirectLight windowed = computeDirectLight(lightScene({ranged}), r.mesh);
    size_t k = 0;
    for (double d : {0.5, 1.0, 1.5, 1.9, 2.5}) {
        const double expected = std::clamp(1.0 - std::pow(d / 2.0, 4.0), 0.0, 1.0) / (d * d);
        EXPECT_NEAR(windowed.irradiance[k++].x, expected, 1e-4 * std::max(expected, 1e-3)) << "d = " << d;
    }
}

TEST(DirectLight, OccluderShadowsAndAHalfShadowIsAveraged) {
    // A 1 m floor patch (one patch), a light 50 m straight above its centre, and an opaque sheet
    // at height 1 m over the half x < 0: the shadow edge runs through the centre. The 4 x 4 strata
    // put 8 points in shadow, so H is half the unshadowed value (within the 1e-3 variation of
    // cos / d^2 across the patch), where a centre sample would say all or nothing.
    const glm::vec3 light(0.0f, 50.0f, 0.0f);
    const Scene scene = lightScene({pointLight(light, glm::vec3(2500.0f))});  // E = 1 at the floor
    test::MeshBuilder b;
    b.grid(glm::vec3(-0.5f, 0.0f, 0.5f), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), 1);  // normal +y
    const DirectLight open = computeDirectLight(scene, b.mesh);
    // The sheet: x in [-2, 0], z in [-2, 2], facing down; its edge casts the shadow edge at x = 0.
    b.grid(glm::vec3(-2.0f, 1.0f, -2.0f), glm::vec3(2, 0, 0), glm::vec3(0, 0, 4), 1);
    const DirectLight shadowed = computeDirectLight(scene, b.mesh);
    EXPECT_NEAR(open.irradiance[0].x, 1.0, 1e-3);
    EXPECT_NEAR(shadowed.irradiance[0].x / open.irradiance[0].x, 0.5, 1e-3);
    EXPECT_EQ(shadowed.stats.shadow.occluded, 8u);

    // A patch wholly under the sheet gets nothing.
    test::MeshBuilder c;
    c.grid(glm::vec3(-1.5f, 0.0f, 0.5f), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), 1);
    c.grid(glm::vec3(-2.0f, 1.0f, -2.0f), glm::vec3(2, 0, 0), glm::vec3(0, 0, 4), 1);
    EXPECT_EQ(computeDirectLight(scene, c.mesh).irradiance[0], glm::dvec3(0.0));
}

TEST(DirectLight, DirectionalLightGivesECosThetaAndShadowsToInfinity) {
    PunctualLight sun;
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(1.0f, -2.0f, 0.0f));
    sun.intensity = glm::vec3(3.0f);
    const Scene scene = lightScene({sun});
    test::MeshBuilder b;
    b.grid(glm::vec3(-0.5f, 0.0f, 0.5f), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), 1);  // floor, normal +y
    const DirectLight lit = computeDirectLight(scene, b.mesh);
    EXPECT_NEAR(lit.irradiance[0].x, 3.0 * 2.0 / std::sqrt(5.0), 1e-5);
    // A sheet 100 m up along the light's way back blocks it (a ray to infinity).
    b.grid(glm::vec3(-60.0f, 100.0f, -5.0f), glm::vec3(20, 0, 0), glm::vec3(0, 0, 10), 1);
    EXPECT_EQ(computeDirectLight(scene, b.mesh).irradiance[0], glm::dvec3(0.0));
}

TEST(DirectLight, NoLightsNoWork) {
    test::MeshBuilder b;
    square(b, glm::vec3(0.0f), glm::vec3(0, 1, 0), 1.0f);
    const DirectLight none = computeDirectLight(lightScene({}), b.mesh);
    EXPECT_TRUE(none.irradiance.empty());
    EXPECT_EQ(none.stats.shadow.shadowRays, 0u);
    EXPECT_EQ(none.stats.lightBufferEntries, 0u);
}

TEST(LightBuffer, SameVisibilityAsTheBvhOnRandomRays) {
    // mirror_glass: walls, a block, a tessellated sphere, a mirror 0.2 mm off the back wall (many
    // near-coincident and grazing cases). Lights at several places, inside the room and inside the
    // sphere; shadow rays from random points in the room's bounds and from points on surfaces.
    const Scene scene = loadScene(test::scenePath("mirror_glass.gltf"));
    MeshingOptions m;
    m.maxPatches = 400;
    const PatchMesh mesh = meshScene(scene, m);
    const TriangleSoup soup = shadowSoup(scene, mesh);
    const Bvh bvh = Bvh::build(soup);
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const glm::vec3 lo = scene.bounds.min - 0.05f, hi = scene.bounds.max + 0.05f;
    const auto randomPoint = [&] { return lo + glm::vec3(unit(rng), unit(rng), unit(rng)) * (hi - lo); };
    std::vector<glm::vec3> lights = {{0.278f, 0.5f, 0.28f}, {0.39f, 0.11f, 0.26f}, {0.05f, 0.05f, 0.55f}};
    for (int i = 0; i < 3; ++i) lights.push_back(randomPoint());
    uint64_t rays = 0, blocked = 0, lbTests = 0, bvhTests = 0;
    for (const glm::vec3& light : lights) {
        const LightBuffer lb = LightBuffer::build(soup, light);
        for (int k = 0; k < 6000; ++k) {
            glm::vec3 origin;
            if (k % 2 == 0) {
                origin = randomPoint();
            } else {  // on a triangle, moved off it
                const uint32_t t = std::uniform_int_distribution<uint32_t>(0, soup.size() - 1)(rng);
                float u = unit(rng), v = unit(rng);
                if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
                const glm::vec3 p0 = soup.corner(t, 0), p1 = soup.corner(t, 1), p2 = soup.corner(t, 2);
                const glm::vec3 n = glm::normalize(triangleNormal(p0, p1, p2));
                const glm::vec3 p = (1 - u - v) * p0 + u * p1 + v * p2;
                origin = offsetRayOrigin(p, glm::dot(n, light - p) > 0.0f ? n : -n);
            }
            const Ray ray{origin, light - origin, 0.0f, kShadowRayEnd};
            RayCounters a, b;
            const bool lbBlocked = lb.occluded(ray, soup, a);
            const bool bvhBlocked = bvh.anyHit(prepareRay(ray), soup, b);
            ASSERT_EQ(lbBlocked, bvhBlocked) << "light " << light.x << "," << light.y << "," << light.z << " origin "
                                             << origin.x << "," << origin.y << "," << origin.z;
            ++rays, blocked += lbBlocked, lbTests += a.triangleTests, bvhTests += b.triangleTests;
        }
    }
    // Both answers occur often enough to mean something.
    EXPECT_GT(blocked, rays / 10);
    EXPECT_LT(blocked, rays * 9 / 10);
    std::printf("light buffer: %.2f triangle tests per shadow ray (BVH: %.2f triangle tests + boxes), %llu rays\n",
                double(lbTests) / double(rays), double(bvhTests) / double(rays), (unsigned long long)rays);
}

// A closed unit box of reflectance rho with no emitter and a point light of intensity I inside:
// all 4 pi I reaches the walls once, so sum_i B_i A_i = rho 4 pi I (1 + rho + rho^2 + ...)
// = rho 4 pi I / (1 - rho). Errors: the patch quadrature of sum H_i A_i (checked alone to 1e-3;
// measured 1.5e-4), the solver tolerance 1e-5, and mostly the hemicube's form factors taken from
// patch centres, which break reciprocity (sum_i A_i F_ij != A_j) at first order in patch size near
// the box's edges and so do not conserve a non-uniform B exactly: measured +4.6e-3 at 150 patches,
// +1.9e-3 at 600 (this test), +1.0e-3 at 1350, independent of the hemicube resolution (32 to 256).
// Tolerance 5e-3.
class PointLightInBox : public ::testing::TestWithParam<Solver> {};

TEST_P(PointLightInBox, TotalExitanceIsRho4PiIOverOneMinusRho) {
    Scene scene = loadScene(test::scenePath("furnace_50.gltf"));
    for (Material& m : scene.materials) m.emittedRadiance = glm::vec3(0.0f);
    const glm::vec3 I(0.7f, 1.0f, 1.3f);
    scene.lights.push_back(pointLight(glm::vec3(0.31f, 0.62f, 0.45f), I));
    MeshingOptions meshing;
    meshing.maxPatches = 600;
    const PatchMesh mesh = meshScene(scene, meshing);
    const double rho = scene.materials[0].rho.x;
    ASSERT_NEAR(rho, 0.5, 1e-6);

    const DirectLight direct = computeDirectLight(scene, mesh);
    glm::dvec3 received(0.0);
    for (size_t i = 0; i < mesh.size(); ++i) received += direct.irradiance[i] * double(mesh.patches[i].area);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(received[c] / (4.0 * kPi * I[c]), 1.0, 1e-3) << c;

    RadiositySettings settings;
    settings.solver = GetParam();
    settings.hemicube = 64;
    settings.solve.tolerance = 1e-5;
    const RadiositySolution solution = solveRadiosityCpu(scene, mesh, settings);
    EXPECT_GT(solution.directLight.shadow.shadowRays, 0u);
    glm::dvec3 exitance(0.0);
    for (size_t i = 0; i < mesh.size(); ++i) exitance += solution.result.radiosity[i] * double(mesh.patches[i].area);
    std::printf("%s: sum H A / 4 pi I - 1 = %.2e, sum B A / (rho 4 pi I / (1 - rho)) - 1 = %.2e (green)\n",
                solverName(GetParam()), received.y / (4.0 * kPi * I.y) - 1.0,
                exitance.y / (rho * 4.0 * kPi * I.y / (1.0 - rho)) - 1.0);
    for (int c = 0; c < 3; ++c) {
        const double expected = rho * 4.0 * kPi * I[c] / (1.0 - rho);
        EXPECT_NEAR(exitance[c] / expected, 1.0, 5e-3) << solverName(GetParam()) << " channel " << c;
    }
}

INSTANTIATE_TEST_SUITE_P(EverySolver, PointLightInBox,
                         ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive),
                         [](const auto& info) {
                             std::string n = solverName(info.param);
                             std::erase(n, '-');
                             return n;
                         });

}  // namespace
}  // namespace luz
