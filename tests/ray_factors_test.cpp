// Ray-cast receiver factors (radiosity/form_factors/ray_factors.h) against closed forms: unoccluded they are
// the closed form (Lambert's polygon formula), at a small receiver's centre or as a large one's
// area mean (the classical area-to-area value), behind a half-plane that hides exactly half of
// the shooter they are the closed form of the visible half, and behind a wall 0.
#include <gtest/gtest.h>

#include <array>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/form_factors/ray_factors.h"

namespace luz {
namespace {

// A 0.2 m square shooter at y = 1 facing down (-y), centred on x = z = 0, and three 1 cm square
// receivers on the floor y = 0 facing up: under the shooter's centre, 0.3 m to the side, and 1 m
// away.
PatchMesh scene() {
    PatchMesh m;
    auto quad = [&](glm::vec3 c, float h, float y, bool down) {
        const uint32_t v = uint32_t(m.vertices.size());
        const glm::vec3 a{c.x - h, y, c.z - h}, b{c.x + h, y, c.z - h}, d{c.x + h, y, c.z + h}, e{c.x - h, y, c.z + h};
        // counter-clockwise seen from the side the normal points to
        if (down) m.vertices.insert(m.vertices.end(), {a, b, d, e});
        else m.vertices.insert(m.vertices.end(), {a, e, d, b});
        Patch p;
        p.corners = {v, v + 1, v + 2, v + 3};
        p.cornerCount = 4;
        p.centre = glm::vec3(c.x, y, c.z);
        p.normal = glm::vec3(0.0f, down ? -1.0f : 1.0f, 0.0f);
        p.area = 4.0f * h * h;
        p.surface = uint32_t(m.patches.size());
        m.patches.push_back(p);
    };
    quad({0.0f, 0.0f, 0.0f}, 0.1f, 1.0f, true);
    quad({0.0f, 0.0f, 0.0f}, 0.005f, 0.0f, false);
    quad({0.3f, 0.0f, 0.0f}, 0.005f, 0.0f, false);
    quad({1.0f, 0.0f, 0.2f}, 0.005f, 0.0f, false);
    m.surfaceCount = uint32_t(m.patches.size());
    return m;
}

double closedForm(const PatchMesh& m, uint32_t receiver, float x0, float x1) {
    const std::array<glm::dvec3, 4> visible = {glm::dvec3(x0, 1.0, -0.1), glm::dvec3(x1, 1.0, -0.1),
                                               glm::dvec3(x1, 1.0, 0.1), glm::dvec3(x0, 1.0, 0.1)};
    return pointToPolygonFormFactor(glm::dvec3(m.patches[receiver].centre), glm::dvec3(m.patches[receiver].normal), visible);
}

// Unoccluded, a 1 cm receiver's factor is the closed form at its centre (its mean over the
// receiver differs from that by under 1e-3 here).
TEST(RayFactors, UnoccludedSmallReceiverIsTheClosedForm) {
    const PatchMesh m = scene();
    const std::array<uint32_t, 3> receivers = {1, 2, 3};
    std::array<float, 3> out{};
    rayReceiverFactors(m, 0, m, receivers, 16, [](const glm::vec3&, const glm::vec3&) { return true; }, out);
    for (size_t k = 0; k < receivers.size(); ++k) {
        const double expected = closedForm(m, receivers[k], -0.1f, 0.1f);
        ASSERT_GT(expected, 0.0);
        EXPECT_NEAR(out[k], expected, 1e-3 * expected) << "receiver " << receivers[k];
    }
}

// A large receiver takes the closed form's mean over its area, not its centre's value: two unit
// squares at right angles sharing an edge exchange F = 0.20004 (the classical closed form for
// perpendicular rectangles with a common edge), where the centre's value is 0.190, 5 % lower.
// Within 1 % with 64 points.
TEST(RayFactors, LargeReceiverTakesTheAreaMeanOfTheClosedForm) {
    PatchMesh m;
    m.vertices = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1},   // the wall x = 0, facing +x
                  {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};  // the floor y = 0, facing +y
    for (uint32_t k = 0; k < 2; ++k) {
        Patch p;
        p.corners = {4 * k, 4 * k + 1, 4 * k + 2, 4 * k + 3};
        p.cornerCount = 4;
        p.surface = k;
        p.area = 1.0f;
        p.centre = k == 0 ? glm::vec3(0.0f, 0.5f, 0.5f) : glm::vec3(0.5f, 0.0f, 0.5f);
        p.normal = k == 0 ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
        m.patches.push_back(p);
    }
    m.surfaceCount = 2;
    const std::array<uint32_t, 1> floor = {1};
    std::array<float, 1> out{};
    rayReceiverFactors(m, 0, m, floor, 64, [](const glm::vec3&, const glm::vec3&) { return true; }, out);
    EXPECT_NEAR(out[0], 0.20004, 0.01 * 0.20004);
    const std::array<glm::dvec3, 4> wall = {glm::dvec3(0, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 1, 1), glm::dvec3(0, 0, 1)};
    EXPECT_LT(pointToPolygonFormFactor(glm::dvec3(0.5, 0.0, 0.5), glm::dvec3(0, 1, 0), wall), 0.195);
}

// An opaque half-plane at y = 0.5 over x < 0 hides, from the receiver under the shooter's centre,
// exactly the shooter's x < 0 half (a segment from the origin to (x, 1, z) crosses y = 0.5 at x / 2).
// Stratified, weighted rays: the visible half's closed form within 3 % (16 rays; each stratum's
// point lies wholly on one side of x = 0).
TEST(RayFactors, HalfHiddenShooterGivesTheVisibleHalfsClosedForm) {
    const PatchMesh m = scene();
    const auto halfPlane = [](const glm::vec3& a, const glm::vec3& b) {
        if ((a.y < 0.5f) == (b.y < 0.5f)) return true;
        const float t = (0.5f - a.y) / (b.y - a.y);
        return !(a.x + t * (b.x - a.x) < 0.0f);
    };
    const std::array<uint32_t, 1> receiver = {1};
    std::array<float, 1> out{};
    rayReceiverFactors(m, 0, m, receiver, 16, halfPlane, out);
    const double expected = closedForm(m, 1, 0.0f, 0.1f);
    EXPECT_NEAR(out[0], expected, 0.03 * expected);
    EXPECT_NEAR(expected, 0.5 * closedForm(m, 1, -0.1f, 0.1f), 1e-9);
    // Behind a wall across everything: nothing.
    rayReceiverFactors(m, 0, m, receiver, 16, [](const glm::vec3&, const glm::vec3&) { return false; }, out);
    EXPECT_EQ(out[0], 0.0f);
}

}  // namespace
}  // namespace luz
