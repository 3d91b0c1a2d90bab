// --spp N's light samples (issue 18 item 5 groundwork, shared/direct_sampling.h): the N subpixel
// samples of a pixel share one stratified set of n x N points per emitter (and per set of cosine
// or sky rays), sample k taking fine stratum (k + rotation) mod N of each of the n coarse strata.
// Tests: the slots' strata are exactly the whole set, each slot's subset one point per coarse
// stratum (and per coarse cell of a nested grid); N = 1 is the single-sample layout; the rotation
// is uniform; and the physics: at a point lit by the Cornell box's small light (and under a sky),
// the mean of the N samples' direct light varies over seeds as one n N-point set does, several
// times less than N independent n-point sets (the layout before), with every slot unbiased alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/mesh/mesher.h"
#include "raytrace/light/pixel_direct.h"
#include "raytrace/trace_scene.h"
#include "scene/gltf_loader.h"
#include "shared/direct_sampling.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz {
namespace {

// Every fine stratum of n x slots is taken by exactly one (slot, j), and each slot's n strata lie
// one in each coarse stratum [c slots, (c + 1) slots), whatever the rotation.
TEST(LightStrata, SlotsTakeEveryStratumOnceAndEachCoarseStratumOnce) {
    for (uint32_t n : {1u, 2u, 3u, 4u, 16u})
        for (uint32_t slots : {1u, 2u, 3u, 4u, 8u, 16u})
            for (uint32_t rotation = 0; rotation < slots; ++rotation) {
                std::vector<int> taken(n * slots, 0);
                for (uint32_t slot = 0; slot < slots; ++slot) {
                    std::set<uint32_t> coarse;
                    for (uint32_t j = 0; j < n; ++j) {
                        const uint32_t f = shared::directSharedIndex(j, slot, slots, rotation);
                        ASSERT_LT(f, n * slots);
                        ++taken[f];
                        coarse.insert(f / slots);
                    }
                    EXPECT_EQ(coarse.size(), n) << n << " x " << slots << " slot " << slot;
                }
                for (uint32_t f = 0; f < n * slots; ++f) EXPECT_EQ(taken[f], 1) << n << " x " << slots << " stratum " << f;
            }
}

// The 2D layout (cosine and sky rays): the n x slots points of a pixel, each at its cell's centre,
// fill every cell of the set's grid once; where n and slots are squares the grid nests and each
// slot's n points hold one coarse cell each (a jittered grid of its own).
TEST(LightStrata, SquareStrataNestSoEachSlotIsAGridOfItsOwn) {
    for (uint32_t n : {1u, 4u, 9u, 16u, 2u, 8u})
        for (uint32_t slots : {1u, 4u, 16u, 2u, 3u}) {
            const uint32_t total = n * slots;
            const uint32_t side = uint32_t(std::lround(std::sqrt(double(total))));
            const bool grid = side * side == total;
            const uint32_t a = uint32_t(std::lround(std::sqrt(double(n))));
            const bool nested = slots > 1 && a * a == n && uint32_t(std::lround(std::sqrt(double(slots)))) *
                                                                   uint32_t(std::lround(std::sqrt(double(slots)))) ==
                                                               slots;
            std::set<std::pair<uint32_t, uint32_t>> cells;
            const uint32_t rotation = slots / 2;
            for (uint32_t slot = 0; slot < slots; ++slot) {
                std::set<std::pair<uint32_t, uint32_t>> coarse;
                for (uint32_t j = 0; j < n; ++j) {
                    const glm::vec2 p = shared::directSharedStratum(shared::directSharedIndex(j, slot, slots, rotation), n,
                                                                    slots, 0.5f, 0.5f);
                    ASSERT_TRUE(p.x > 0.0f && p.x < 1.0f && p.y > 0.0f && p.y < 1.0f);
                    cells.insert(grid ? std::pair{uint32_t(p.x * side), uint32_t(p.y * side)}
                                      : std::pair{uint32_t(p.x * total), 0u});
                    coarse.insert({uint32_t(p.x * a), uint32_t(p.y * a)});
                }
                if (nested) EXPECT_EQ(coarse.size(), n) << n << " x " << slots << " slot " << slot;
            }
            EXPECT_EQ(cells.size(), total) << n << " x " << slots;
        }
    // One slot is the single-sample layout, bit for bit (the --spp 1 image depends on it).
    for (uint32_t n : {1u, 4u, 6u, 16u})
        for (uint32_t k = 0; k < n; ++k) {
            EXPECT_EQ(shared::directSharedIndex(k, 0, 1, 0), k);
            EXPECT_EQ(shared::directSharedStratum(k, n, 1, 0.3f, 0.7f), shared::directStratum(k, n, 0.3f, 0.7f));
        }
}

// The rotation is uniform over the slots (each slot's own estimate rests on it), and 0 for one slot.
TEST(LightStrata, RotationIsUniform) {
    for (uint32_t slots : {2u, 3u, 4u, 16u}) {
        std::vector<double> count(slots, 0.0);
        const uint32_t draws = 16000;
        for (uint32_t p = 0; p < draws; ++p) ++count.at(shared::directSlotRotation(p, 0u, 7u, slots));
        const double expected = double(draws) / slots, sigma = std::sqrt(expected * (1.0 - 1.0 / slots));
        for (double c : count) EXPECT_NEAR(c, expected, 5.0 * sigma) << slots;
    }
    EXPECT_EQ(shared::directSlotRotation(12345u, 2u, 9u, 1u), 0u);
}

// The ray pass's scene of a glTF file meshed into at most `patches` patches (the emitters' triangles
// are the patch mesh's, as luz render samples them); no radiance (only the direct light is read).
TraceScene meshedTraceScene(const std::filesystem::path& path, uint32_t patches) {
    const Scene scene = loadScene(path);
    MeshingOptions meshing;
    meshing.maxPatches = patches;
    const PatchMesh mesh = meshScene(scene, meshing);
    return makeTraceScene(scene.materials, mesh, std::vector<glm::vec3>(mesh.vertices.size()));
}

struct Spread {
    double mean = 0.0, variance = 0.0;
};

// Mean and variance over `seeds` pixels of estimate(pixel) (summed over the channels).
template <typename F>
Spread spread(uint32_t seeds, F&& estimate) {
    double sum = 0.0, sum2 = 0.0;
    for (uint32_t p = 0; p < seeds; ++p) {
        const glm::vec3 h = estimate(p);
        const double v = double(h.x) + double(h.y) + double(h.z);
        sum += v, sum2 += v * v;
    }
    const double mean = sum / seeds;
    return {mean, std::max(0.0, sum2 / seeds - mean * mean) * seeds / (seeds - 1.0)};
}

constexpr uint32_t kSlots = 4;        // --spp 4
constexpr uint32_t kPerSample = 4;    // its light samples per subpixel sample: --light-samples 16
constexpr uint32_t kSeeds = 3000;     // pixels, i.e. independent draws of the whole set
constexpr uint32_t kPixels = 65536;   // a 256 x 256 image: the old seeds were pixel + k x pixels

// The three estimators of one pixel's direct light at (x, n): the N subpixel samples' mean with the
// shared set (now), with N independent sets (before: seeds pixel + k x pixels), and one set of
// n N points at one sample (--spp 1 --light-samples 16, what the shared set should match).
struct Estimators {
    Spread shared, independent, single;
    std::vector<Spread> perSlot;
};

Estimators estimators(const PixelDirectLight& perSample, const PixelDirectLight& whole, glm::vec3 x, glm::vec3 n) {
    Estimators e;
    e.shared = spread(kSeeds, [&](uint32_t p) {
        ShadowStats st;
        glm::vec3 sum(0.0f);
        for (uint32_t k = 0; k < kSlots; ++k) sum += perSample.irradiance(x, n, p, 0, st, LightShare{k, kSlots});
        return sum / float(kSlots);
    });
    e.independent = spread(kSeeds, [&](uint32_t p) {
        ShadowStats st;
        glm::vec3 sum(0.0f);
        for (uint32_t k = 0; k < kSlots; ++k) sum += perSample.irradiance(x, n, p + k * kPixels, 0, st);
        return sum / float(kSlots);
    });
    e.single = spread(kSeeds, [&](uint32_t p) {
        ShadowStats st;
        return whole.irradiance(x, n, p, 0, st);
    });
    for (uint32_t k = 0; k < kSlots; ++k)
        e.perSlot.push_back(spread(kSeeds, [&](uint32_t p) {
            ShadowStats st;
            return perSample.irradiance(x, n, p, 0, st, LightShare{k, kSlots});
        }));
    return e;
}

// Sums of the estimators' variances over a set of points, and each slot's mean against the
// reference (a 256-point set's mean over the seeds) in units of its standard error.
struct Study {
    double shared = 0.0, independent = 0.0, single = 0.0, worstSlotBias = 0.0;
};

Study study(const TraceScene& scene, const PixelDirectOptions& base, const std::vector<glm::vec3>& points, glm::vec3 n) {
    const ShadowTester shadows(scene.triangles, scene.lights, true);
    PixelDirectOptions o = base;
    o.lightSamples = kPerSample;
    const PixelDirectLight perSample(scene, shadows, o);
    o.lightSamples = kPerSample * kSlots;
    const PixelDirectLight whole(scene, shadows, o);
    o.lightSamples = 256;
    const PixelDirectLight fine(scene, shadows, o);
    Study s;
    for (const glm::vec3& x : points) {
        const Estimators e = estimators(perSample, whole, x, n);
        s.shared += e.shared.variance, s.independent += e.independent.variance, s.single += e.single.variance;
        const Spread reference = spread(kSeeds / 4, [&](uint32_t p) {
            ShadowStats st;
            return fine.irradiance(x, n, p, 0, st);
        });
        for (const Spread& slot : e.perSlot) {
            const double se = std::sqrt(slot.variance / kSeeds + reference.variance / (kSeeds / 4)) + 1e-12;
            s.worstSlotBias = std::max(s.worstSlotBias, std::fabs(slot.mean - reference.mean) / se);
        }
    }
    std::printf("variance summed over %zu points: shared %.4g, independent %.4g (%.2fx), one set of %u %.4g; "
                "worst slot mean off by %.2f sigma\n",
                points.size(), s.shared, s.independent, s.independent / s.shared, kPerSample * kSlots, s.single,
                s.worstSlotBias);
    return s;
}

// The bound: one 16-point set, stratified along the emitter, against four independent 4-point
// ones. For a smooth integrand 1D stratification's variance falls as 1/n^3 in the stratified
// coordinate (the other, free, as 1/n), so the gain lies between 1 and 16 and depends on how much
// of the spread the free coordinate carries: measured 3.24x summed over 25 points of the Cornell
// box's floor (2 000 patches, so the light is many small triangles along its CDF); bound 2x, far
// outside the noise of two variance estimates from 3 000 draws each (a few per cent). Each slot's
// mean is unbiased alone (measured worst 3.4 sigma of 100 slot-point means; bound 4.5).
// And at one point the N samples together are exactly one set of 16: with 4 points a sample its
// one cosine ray a sample fills a 2 x 2 grid as a 16-point set's four do, and the MIS weights (4
// and 1 a sample, 16 and 4 a set) are the same, so the slots' mean is --spp 1 --light-samples 16's
// estimate of the pixel, to float rounding (the union of the slots is the whole set, end to end).
TEST(LightStrata, SharedSetIsLessNoisyThanIndependentSetsUnderAnAreaLight) {
    const TraceScene ts = meshedTraceScene(test::scenePath("cornell_box.gltf"), 2000);
    std::vector<glm::vec3> floor;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) floor.push_back({0.04f + 0.12f * i, 0.0f, 0.04f + 0.12f * j});
    const glm::vec3 up(0.0f, 1.0f, 0.0f);
    const Study s = study(ts, PixelDirectOptions{}, floor, up);
    EXPECT_GT(s.independent, 2.0 * s.shared);
    EXPECT_LT(s.shared, 1.1 * s.single);
    EXPECT_LT(s.worstSlotBias, 4.5);

    const ShadowTester shadows(ts.triangles, ts.lights, true);
    const PixelDirectLight perSample(ts, shadows, PixelDirectOptions{kPerSample, glm::vec3(0.0f)});
    const PixelDirectLight whole(ts, shadows, PixelDirectOptions{kPerSample * kSlots, glm::vec3(0.0f)});
    double worst = 0.0;
    for (const glm::vec3& x : floor)
        for (uint32_t p = 0; p < 200; ++p) {
            ShadowStats st;
            glm::vec3 sum(0.0f);
            for (uint32_t k = 0; k < kSlots; ++k) sum += perSample.irradiance(x, up, p, 0, st, LightShare{k, kSlots});
            const glm::vec3 one = whole.irradiance(x, up, p, 0, st);
            worst = std::max(worst, double(glm::length(sum / float(kSlots) - one) / (glm::length(one) + 1e-3f)));
        }
    std::printf("slots' mean against one set of 16: worst relative difference %.2e\n", worst);
    EXPECT_LT(worst, 1e-5);
}

// The sky's cosine rays (a long wall on a floor under a uniform sky, no emitters): the n N
// directions nest as a 4 x 4 jittered grid whose 2 x 2 coarse cells each slot fills once, against
// four independent 2 x 2 grids. Here a 16-point grid itself gains little on four 2 x 2 ones (the
// variance falls as about 1/n from 4 to 16 directions at these points: the horizon crosses a
// share of the cells that hardly changes), so the test asks only what the layout guarantees: no
// noisier than the independent sets (measured 1.13x less), as noisy as one set of 16 (the set it
// forms), every slot unbiased alone.
TEST(LightStrata, SharedSetUnderTheSkyIsOneSetOfThePixelsRays) {
    const auto path = test::scratchDir("light_strata_sky") / "wall.gltf";
    test::writeFile(path, test::gltfScene({test::quadY(-3.0f, -3.0f, 3.0f, 3.0f, 0.0f, true, glm::vec3(0.5f)),
                                           test::box({-0.5f, 0.0f, -2.0f}, {0.5f, 0.6f, 2.0f}, false, glm::vec3(0.5f))},
                                          test::GltfCamera{}));
    const TraceScene ts = meshedTraceScene(path, 300);
    std::vector<glm::vec3> points;
    for (float d : {0.55f, 0.7f, 0.9f, 1.2f}) points.push_back({d, 0.0f, 0.1f});
    PixelDirectOptions o;
    o.sky = glm::vec3(1.0f);
    const Study s = study(ts, o, points, {0.0f, 1.0f, 0.0f});
    EXPECT_GT(s.independent, s.shared);
    EXPECT_LT(s.shared, 1.1 * s.single);
    EXPECT_LT(s.worstSlotBias, 4.5);
}


// The cosine rays see the visibility the area samples see (pixel_direct.cpp: the nearest emitter
// along the ray, then a shadow ray to it). A 2 x 2 emitter 0.5 above a point, so near that the
// cosine rays carry a large share of the MIS, half hidden by an opaque plate at 0.25 whose edge
// lies over the point: the direct light is pi L F(point -> the visible half) (Lambert's closed
// form, no occlusion left to model), and 0 where a plate hides all of it. Both ways of finding
// the emitter: through the emitters' own BVH (few emissive triangles), and through the scene's
// closest hit (the emitter cut into 32 triangles, more than half the scene's). Measured 0.01-0.09 %
// off the closed form over 10 000 pixels of 16 + 4 rays (bound 1 %; with the cosine rays' shadow
// test left out the half-hidden emitter reads 30 % high), and exactly 0 behind the wide plate.
TraceScene hiddenEmitterScene(float plateX1, uint32_t emitterCuts) {
    TraceScene ts;
    Material light, plate;
    light.emittedRadiance = glm::vec3(2.0f);
    ts.materials = {light, plate};
    const auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t material) {
        for (const glm::vec3& v : {a, b, c, a, c, d}) ts.triangles.corners.push_back(v);
        ts.triangleMaterial.insert(ts.triangleMaterial.end(), 2, material);
        ts.triangleObject.insert(ts.triangleObject.end(), 2, material);
    };
    // The emitter faces down (-y): counter-clockwise seen from below.
    for (uint32_t i = 0; i < emitterCuts; ++i) {
        const float x0 = -1.0f + 2.0f * float(i) / float(emitterCuts), x1 = -1.0f + 2.0f * float(i + 1) / float(emitterCuts);
        quad({x0, 0.5f, -1.0f}, {x1, 0.5f, -1.0f}, {x1, 0.5f, 1.0f}, {x0, 0.5f, 1.0f}, 0);
    }
    quad({-3.0f, 0.25f, -3.0f}, {plateX1, 0.25f, -3.0f}, {plateX1, 0.25f, 3.0f}, {-3.0f, 0.25f, 3.0f}, 1);
    ts.cornerRadiance.assign(ts.triangles.corners.size(), glm::vec3(0.0f));
    return ts;
}

TEST(LightStrata, CosineRaysAndAreaSamplesSeeOneVisibility) {
    const glm::vec3 x(0.0f), up(0.0f, 1.0f, 0.0f);
    const std::vector<glm::dvec3> visibleHalf = {{0.0, 0.5, -1.0}, {1.0, 0.5, -1.0}, {1.0, 0.5, 1.0}, {0.0, 0.5, 1.0}};
    const double expected = 2.0 * 3.14159265358979 * pointToPolygonFormFactor(glm::dvec3(x), glm::dvec3(up), visibleHalf);
    for (uint32_t cuts : {1u, 16u}) {
        for (float plateX1 : {0.0f, 3.0f}) {
            const TraceScene ts = hiddenEmitterScene(plateX1, cuts);
            const ShadowTester shadows(ts.triangles, ts.lights, true);
            const PixelDirectLight direct(ts, shadows, PixelDirectOptions{16, glm::vec3(0.0f)});
            double sum = 0.0;
            ShadowStats st;
            constexpr uint32_t kDraws = 10000;
            for (uint32_t p = 0; p < kDraws; ++p) sum += direct.irradiance(x, up, p, 0, st).x;
            const double h = sum / kDraws;
            std::printf("emitter in %u triangles, plate to x = %.0f: H %.5f, closed form %.5f\n", 2 * cuts, plateX1, h,
                        plateX1 > 0.0f ? 0.0 : expected);
            EXPECT_EQ(st.shadowRays, uint64_t(kDraws) * (16 + 4)) << cuts;
            if (plateX1 > 0.0f) EXPECT_EQ(h, 0.0) << cuts;
            else EXPECT_NEAR(h / expected, 1.0, 0.01) << cuts;
        }
    }
}

}  // namespace
}  // namespace luz
