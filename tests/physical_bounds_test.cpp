// The physical bounds checked after every solve (radiosity/solve/physical_bounds.h, issue 16 item 3):
// the bound's value, the tolerance it allows, and the error luz render stops with.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "radiosity/solve/physical_bounds.h"

namespace luz {
namespace {

RadiosityProblem twoPatches() {
    RadiosityProblem p;
    p.emission = {glm::dvec3(10.0, 5.0, 0.0), glm::dvec3(0.0)};
    p.rho = {glm::dvec3(0.5), glm::dvec3(0.2, 0.8, 0.5)};
    p.area = {1.0, 2.0};
    return p;
}

TEST(PhysicalBounds, MaxEmissionOverOneMinusTheLargestReflectance) {
    const RadiosityBound b = radiosityBound(twoPatches());
    EXPECT_DOUBLE_EQ(b.limit, 10.0 / (1.0 - 0.8));
    EXPECT_DOUBLE_EQ(b.rhoMax, 0.8);
    // The sky's pi L is tighter here; a larger one is not taken.
    EXPECT_DOUBLE_EQ(withSky(b, 1.0).limit, std::numbers::pi);
    EXPECT_DOUBLE_EQ(withSky(b, 100.0).limit, b.limit);
    EXPECT_DOUBLE_EQ(withSky(b, 0.0).limit, b.limit);
}

// Surfaces both mirror and diffuse raise rho_max to the smaller of rho_max S (S the rows' bound)
// and their largest albedo. Pure mirrors keep rows within 1, and the plain bound. Polished plates
// (rho 0.55, k_r 0.45, S 1.8) take rho_max S = 0.99. The half-mirror Cornell box (white walls
// 0.725; its back wall metallic 0.5 of base colour 0.95: rho 0.475 + k_r 0.475, S 1.9) takes the
// wall's albedo 0.95, where rho_max S = 1.38 would give none. With S at its limit 1 / (1 - k) and
// albedo 1 there is no bound.
TEST(PhysicalBounds, SurfacesBothMirrorAndDiffuseRaiseItOnlyAsFarAsTheyPassLightOn) {
    RadiosityProblem p = twoPatches();
    EXPECT_DOUBLE_EQ(radiosityBound(p, PassingSurfaces{1.0, 0.95}).rhoMax, 0.8) << "rows within 1: the plain bound";
    p.rho = {glm::dvec3(0.55), glm::dvec3(0.55)};
    const RadiosityBound plates = radiosityBound(p, PassingSurfaces{1.8, 1.0});
    EXPECT_DOUBLE_EQ(plates.rhoMax, 0.55 * 1.8);
    EXPECT_DOUBLE_EQ(plates.limit, 10.0 / (1.0 - 0.55 * 1.8));
    EXPECT_NE(plates.why.find("rho_max S"), std::string::npos) << plates.why;
    p.rho = {glm::dvec3(0.725), glm::dvec3(0.475)};
    const RadiosityBound cornell = radiosityBound(p, PassingSurfaces{1.9, 0.95});
    EXPECT_DOUBLE_EQ(cornell.rhoMax, 0.95);
    EXPECT_NE(cornell.why.find("albedo"), std::string::npos) << cornell.why;
    p.rho = {glm::dvec3(0.55), glm::dvec3(0.55)};
    EXPECT_EQ(radiosityBound(p, PassingSurfaces{1.0 / 0.55, 1.0}).limit, INFINITY);
}

// Allowed: limit (1 + 1e-3 + 0.03 rho_max / (1 - rho_max)) + errorBound max B. Just below passes,
// just above fails, and the error bound widens it; a NaN or an infinity anywhere fails.
TEST(PhysicalBounds, TheToleranceIsRoundingDiscretisationAndTheSolversErrorBound) {
    RadiosityBound b;
    b.limit = 10.0;
    b.rhoMax = 0.5;
    const double allowed = 10.0 * (1 + kBoundRoundingSlack + kViewExcess * 0.5 / 0.5);
    EXPECT_DOUBLE_EQ(allowedRadiosity(b, -1.0, 1.0), allowed);
    std::vector<glm::dvec3> B = {glm::dvec3(1.0), glm::dvec3(allowed * 0.9999)};
    EXPECT_FALSE(findBoundViolation(B, b, -1.0).has_value());
    B[1].y = allowed * 1.0001;
    const auto v = findBoundViolation(B, b, -1.0);
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->index, 1u);
    // An error bound of 1e-3 of max B allows 1e-3 of it more.
    EXPECT_FALSE(findBoundViolation(B, b, 1e-3).has_value());
    B[0].z = std::nan("");
    EXPECT_EQ(findBoundViolation(B, b, 1.0)->index, 0u);
    B[0].z = INFINITY;
    EXPECT_EQ(findBoundViolation(B, b, 1.0)->index, 0u);
}

TEST(PhysicalBounds, AViolationNamesTheSourceTheSolverAndThePatch) {
    RadiosityBound b = radiosityBound(twoPatches());
    const std::vector<glm::dvec3> B = {glm::dvec3(1.0), glm::dvec3(1e16)};
    try {
        checkPhysicalBounds(B, b, 1e-3, "scene.gltf", "progressive solve on the device", "patch");
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("scene.gltf"), std::string::npos) << m;
        EXPECT_NE(m.find("progressive solve on the device"), std::string::npos) << m;
        EXPECT_NE(m.find("patch 1 "), std::string::npos) << m;
        EXPECT_NE(m.find("max E / (1 - rho_max)"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(checkPhysicalBounds({glm::dvec3(50.0)}, b, -1.0, "scene.gltf", "jacobi", "patch"));
}

}  // namespace
}  // namespace luz
