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
