// Ray casting: the watertight triangle test, robust origin offsets, BVH and grid invariants, and the
// three accelerators (bvh, grid, none) agreeing on the closest hit of thousands of random rays over
// random soups and the meshed Cornell box.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "radiosity/mesh/mesher.h"
#include "raytrace/accel/accel.h"
#include "raytrace/trace_scene.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

glm::vec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (;;) {
        const glm::vec3 v(g(rng), g(rng), g(rng));
        const float l = glm::length(v);
        if (l > 1e-3f) return v / l;
    }
}

// Small triangles scattered in the unit cube, a few large ones spanning many grid cells, and a few
// degenerate ones (never hit, must not upset any builder).
TriangleSoup randomSoup(uint32_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), jitter(-0.05f, 0.05f);
    TriangleSoup soup;
    for (uint32_t i = 0; i < count; ++i) {
        const glm::vec3 c(unit(rng), unit(rng), unit(rng));
        const float scale = i % 100 == 0 ? 10.0f : 1.0f;
        for (int k = 0; k < 3; ++k)
            soup.corners.push_back(c + scale * glm::vec3(jitter(rng), jitter(rng), jitter(rng)));
        if (i % 500 == 7) soup.corners.back() = soup.corners[soup.corners.size() - 2];  // zero area
    }
    return soup;
}

std::vector<Ray> randomRays(uint32_t count, const glm::vec3& lo, const glm::vec3& hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<Ray> rays;
    for (uint32_t i = 0; i < count; ++i) {
        Ray r;
        r.origin = lo + glm::vec3(unit(rng), unit(rng), unit(rng)) * (hi - lo);
        r.dir = randomUnit(rng);
        if (i % 8 == 0) r.dir = glm::vec3(0.0f), r.dir[i / 8 % 3] = (i / 24) % 2 ? 1.0f : -1.0f;  // axis-aligned
        if (i % 8 == 1) r.dir.x = 0.0f;  // in a coordinate plane
        rays.push_back(r);
    }
    return rays;
}

struct Agreement {
    size_t hits = 0;
    RayCounters counters[3];
};

// Every accelerator reports bitwise the same t and triangle: they all run the same triangle test on
// the same floats and break ties in t by the lower index, so any difference is a missed triangle.
Agreement expectAgreement(const TriangleSoup& soup, const std::vector<Ray>& rays,
                          std::span<const uint32_t> objects = {}) {
    const RayCaster bvh(soup, Accel::bvh), grid(soup, Accel::grid), none(soup, Accel::none, objects);
    Agreement a;
    size_t mismatches = 0;
    for (const Ray& r : rays) {
        const RayHit h0 = none.closestHit(r, a.counters[2]);
        const RayHit h1 = bvh.closestHit(r, a.counters[0]);
        const RayHit h2 = grid.closestHit(r, a.counters[1]);
        a.hits += h0.hit();
        if (h1.triangle != h0.triangle || h1.t != h0.t || h2.triangle != h0.triangle || h2.t != h0.t) {
            if (++mismatches <= 5)
                ADD_FAILURE() << "ray from (" << r.origin.x << ", " << r.origin.y << ", " << r.origin.z << ") dir ("
                              << r.dir.x << ", " << r.dir.y << ", " << r.dir.z << "): none " << h0.triangle << " t "
                              << h0.t << ", bvh " << h1.triangle << " t " << h1.t << ", grid " << h2.triangle << " t "
                              << h2.t;
        }
        RayCounters scratch;
        EXPECT_EQ(bvh.anyHit(r, scratch), h0.hit());
        EXPECT_EQ(grid.anyHit(r, scratch), h0.hit());
        EXPECT_EQ(none.anyHit(r, scratch), h0.hit());
    }
    EXPECT_EQ(mismatches, 0u);
    return a;
}

TEST(RayTriangle, FrontOnlyTrianglesAreHitFromTheFrontOnly) {
    const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);  // counter-clockwise seen from +z
    float t, u, v;
    const PreparedRay down = prepareRay(Ray{{0.25f, 0.25f, 1.0f}, {0, 0, -1}});
    const PreparedRay up = prepareRay(Ray{{0.25f, 0.25f, -1.0f}, {0, 0, 1}});
    EXPECT_TRUE(intersectTriangle(down, a, b, c, true, kRayInfinity, t, u, v));
    EXPECT_FLOAT_EQ(t, 1.0f);
    EXPECT_FLOAT_EQ(u, 0.25f);
    EXPECT_FLOAT_EQ(v, 0.25f);
    EXPECT_FALSE(intersectTriangle(up, a, b, c, true, kRayInfinity, t, u, v));
    EXPECT_TRUE(intersectTriangle(up, a, b, c, false, kRayInfinity, t, u, v));
    EXPECT_FALSE(intersectTriangle(down, a, b, c, false, 0.5f, t, u, v));  // beyond tMax
    EXPECT_GT(glm::dot(triangleNormal(a, b, c), glm::vec3(0, 0, 1)), 0.0f);
}

TEST(RayTriangle, WatertightOnSharedEdgesAndVertices) {
    // A 16 x 16 quad grid on a slanted plane: rays aimed at its vertices and edge midpoints from
    // random directions must all hit something (a gap would let one through).
    TriangleSoup soup;
    auto at = [](int i, int j) { return glm::vec3(i / 16.0f, j / 16.0f, 0.3f * i / 16.0f + 0.1f * j / 16.0f); };
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j)
            for (const glm::vec3& p :
                 {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)})
                soup.corners.push_back(p);
    std::mt19937 rng(7);
    std::vector<Ray> rays;
    for (int i = 1; i < 16; ++i)
        for (int j = 1; j < 16; ++j)
            for (const glm::vec3& target :
                 {at(i, j), 0.5f * (at(i, j) + at(i + 1, j)), 0.5f * (at(i, j) + at(i + 1, j + 1))}) {
                glm::vec3 d = randomUnit(rng);
                if (d.z > 0.0f) d.z = -d.z;
                d.z -= 0.2f;
                rays.push_back(Ray{target - 2.0f * d, d});
            }
    for (Accel accel : {Accel::bvh, Accel::grid, Accel::none}) {
        const RayCaster caster(soup, accel);
        RayCounters counters;
        size_t misses = 0;
        for (const Ray& r : rays) misses += !caster.closestHit(r, counters).hit();
        EXPECT_EQ(misses, 0u) << accelName(accel);
    }
}

TEST(RayOffset, MovesToTheNormalSideByAnAmountThatScalesWithPosition) {
    std::mt19937 rng(3);
    for (float magnitude : {0.0f, 1e-3f, 0.5f, 1.0f, 100.0f, 1e4f, 1e6f}) {
        for (int i = 0; i < 200; ++i) {
            const glm::vec3 p = magnitude * randomUnit(rng);
            const glm::vec3 n = randomUnit(rng);
            const glm::vec3 q = offsetRayOrigin(p, n);
            const glm::dvec3 dq = glm::dvec3(q) - glm::dvec3(p);
            EXPECT_GT(glm::dot(dq, glm::dvec3(n)), 0.0) << magnitude;
            // At most 256 ulps per coordinate (ulp(x) <= 2^-23 |x|), or 1/65536 near the origin.
            for (int k = 0; k < 3; ++k)
                EXPECT_LE(std::fabs(dq[k]), 256.0 * std::ldexp(1.0, -23) * std::fabs(p[k]) + 1.0 / 65536.0);
        }
    }
}

// The scene's scale keeps the near-origin step a negligible fraction of small models (a model in
// kilometres): a model 2^20 times smaller is offset 2^20 times less near the origin (exactly).
TEST(RayOffset, NearTheOriginTheStepFollowsTheSceneScale) {
    TriangleSoup soup;
    soup.corners = {{0.56f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
    EXPECT_EQ(offsetScale(soup), 1.0f);  // metre-sized scenes keep Wachter & Binder's constants
    soup.corners[0].x = 1000.0f;
    EXPECT_EQ(offsetScale(soup), 1.0f);  // never above 1: large scenes keep the published constants
    soup.corners[0].x = -1e-3f;
    EXPECT_EQ(offsetScale(soup), std::ldexp(1.0f, -9));  // 0.00195 >= 0.001
    soup.corners[0].x = 0.3f;
    EXPECT_EQ(offsetScale(soup), 0.5f);
    const glm::vec3 n(0.0f, 1.0f, 0.0f), p(0.001f, 0.0f, 0.0f);
    const float big = offsetRayOrigin(p, n).y, small = offsetRayOrigin(p * std::ldexp(1.0f, -20), n, std::ldexp(1.0f, -20)).y;
    EXPECT_FLOAT_EQ(big, 1.0f / 65536.0f);
    EXPECT_FLOAT_EQ(small, big * std::ldexp(1.0f, -20));
}

TEST(Bvh, IsAValidDepthFirstHierarchyWithSmallLeaves) {
    const TriangleSoup soup = randomSoup(3000, 1);
    const Bvh bvh = Bvh::build(soup);
    ASSERT_FALSE(bvh.nodes.empty());
    std::vector<int> seen(soup.size(), 0);
    size_t leaves = 0;
    for (uint32_t i = 0; i < bvh.nodes.size(); ++i) {
        const BvhNode& n = bvh.nodes[i];
        if (n.leaf()) {
            ++leaves;
            EXPECT_LE(n.count(), 4u);
            for (uint32_t k = n.childOrFirst; k < n.childOrFirst + n.count(); ++k) {
                const uint32_t t = bvh.triangleIndices[k];
                ++seen[t];
                for (uint32_t c = 0; c < 3; ++c) {
                    EXPECT_TRUE(glm::all(glm::greaterThanEqual(soup.corner(t, c), n.boxMin)));
                    EXPECT_TRUE(glm::all(glm::lessThanEqual(soup.corner(t, c), n.boxMax)));
                }
            }
        } else {
            ASSERT_LT(n.childOrFirst, bvh.nodes.size());
            EXPECT_GT(n.childOrFirst, i + 1);  // first child is i + 1 (depth-first), the second after it
            for (uint32_t child : {i + 1, n.childOrFirst}) {
                EXPECT_TRUE(glm::all(glm::greaterThanEqual(bvh.nodes[child].boxMin, n.boxMin)));
                EXPECT_TRUE(glm::all(glm::lessThanEqual(bvh.nodes[child].boxMax, n.boxMax)));
            }
        }
    }
    for (uint32_t t = 0; t < soup.size(); ++t) ASSERT_EQ(seen[t], 1) << "triangle " << t;
    EXPECT_EQ(leaves, bvh.leafCount);
    EXPECT_EQ(bvh.nodes.size(), 2 * leaves - 1);
    EXPECT_LE(bvh.depth, kBvhMaxDepth);
}

TEST(Grid, ResolutionFollowsTheExtentsAndTriangleCount) {
    TriangleSoup soup;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < 4000; ++i) {
        const glm::vec3 c(4.0f * unit(rng), unit(rng), unit(rng));
        soup.corners.insert(soup.corners.end(), {c, c + glm::vec3(0.01f, 0, 0), c + glm::vec3(0, 0.01f, 0.01f)});
    }
    const UniformGrid g = UniformGrid::build(soup);
    // 3 cells per triangle: 12000 cells over a 4 x 1 x 1 box: about 36 x 9 x 9.
    EXPECT_NEAR(double(g.resolution.x) / g.resolution.y, 4.0, 0.6);
    EXPECT_EQ(g.resolution.y, g.resolution.z);
    EXPECT_GT(g.cellCount(), 6000u);
    EXPECT_LT(g.cellCount(), 24000u);
    EXPECT_EQ(g.cellOffsets.size(), g.cellCount() + 1u);
    EXPECT_EQ(g.cellOffsets.back(), g.cellTriangles.size());
}

TEST(Accel, RandomSoupsGiveTheSameClosestHit) {
    for (uint32_t seed : {11u, 12u}) {
        const TriangleSoup soup = randomSoup(2000, seed);
        const Agreement a = expectAgreement(soup, randomRays(3000, glm::vec3(-0.5f), glm::vec3(1.5f), seed + 100));
        EXPECT_GT(a.hits, 400u);  // the comparison is not vacuous (about 600 hit)
        EXPECT_LT(a.hits, 3000u);  // and misses are compared too
        EXPECT_LT(a.counters[0].triangleTests * 10, a.counters[2].triangleTests);
    }
}

TEST(Accel, CornellBoxGivesTheSameClosestHitAndTheBvhTestsFarFewerTriangles) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 2000;
    const PatchMesh mesh = meshScene(scene, m);
    const TraceScene ts = makeTraceScene(scene.materials, mesh, std::vector<glm::vec3>(mesh.vertices.size()));
    ASSERT_GT(ts.size(), 2000u);
    // Origins inside the room and around it: coplanar, edge-sharing axis-aligned walls are where ties
    // and slab-test rounding show up.
    const glm::vec3 lo = scene.bounds.min - 0.2f * (scene.bounds.max - scene.bounds.min);
    const glm::vec3 hi = scene.bounds.max + 0.2f * (scene.bounds.max - scene.bounds.min);
    const Agreement a = expectAgreement(ts.triangles, randomRays(5000, lo, hi, 42), ts.triangleObject);
    EXPECT_GT(a.hits, 2000u);  // about 2350: many origins lie outside the open room
    const double rays = 5000.0;
    const double bvhTests = double(a.counters[0].triangleTests) / rays;
    const double gridTests = double(a.counters[1].triangleTests) / rays;
    const double noneTests = double(a.counters[2].triangleTests) / rays;
    std::printf("Cornell box, %u triangles: triangle tests per ray bvh %.1f, grid %.1f, none %.1f; "
                "box tests bvh %.1f\n",
                ts.size(), bvhTests, gridTests, noneTests, double(a.counters[0].boxTests) / rays);
    EXPECT_LT(bvhTests * 20.0, noneTests);
    EXPECT_LT(gridTests * 5.0, noneTests);
}

}  // namespace
}  // namespace luz
