// Adaptive antialiasing (--refine-spp N, render/adaptive_samples.h): the pixels whose --spp samples
// disagree are sampled again at N new points. Tests: a penumbra against its closed form (the floor
// of shadow_scene.h has no indirect light, so each pixel's truth is rho / pi times the emitter's
// unoccluded form factor, integrated over the pixel), closer with refinement and unbiased over the
// pixels it refines; the furnaces, which have only noise to refine, keep B = E / (1 - rho); the CPU
// twin (primary rays at the refined pixels) agrees with the device (raster and ray passes over the
// whole image at the new points); bad values are usage errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "raytrace/whitted_cpu.h"
#include "render/adaptive_samples.h"
#include "support/furnace_reading.h"
#include "support/render_run.h"
#include "support/shadow_scene.h"
#include "support/test_support.h"

namespace luz {
namespace {

using test::Rendered;

constexpr uint32_t kSide = 64;

// The floor's radiance at (x, 0, z) of shadow_scene.h: rho / pi x M F, M = 1 the light's exitance and
// F the form factor to the part of the light the plate does not hide. Seen from the floor point p,
// the plate (the square [0.35, 0.65]^2 at y = 0.3) covers, in the light's plane y = 1, the square of
// points p + (q - p) / 0.3: an axis-aligned square, so the hidden part of the light (the square
// [0.4, 0.6]^2) is a rectangle, and F = F(light) - F(light and that square).
double floorRadiance(double x, double z) {
    const glm::dvec3 p(x, 0.0, z), up(0.0, 1.0, 0.0);
    const auto rectangle = [&](double x0, double x1, double z0, double z1) {
        if (!(x1 > x0) || !(z1 > z0)) return 0.0;
        const std::array<glm::dvec3, 4> corners{glm::dvec3(x0, 1.0, z0), glm::dvec3(x1, 1.0, z0),
                                                glm::dvec3(x1, 1.0, z1), glm::dvec3(x0, 1.0, z1)};
        return std::fabs(pointToPolygonFormFactor(p, up, corners));
    };
    const auto shadowOf = [](double plate, double at) { return at + (plate - at) / 0.3; };
    const double hx0 = std::max(0.4, shadowOf(0.35, x)), hx1 = std::min(0.6, shadowOf(0.65, x));
    const double hz0 = std::max(0.4, shadowOf(0.35, z)), hz1 = std::min(0.6, shadowOf(0.65, z));
    const double f = rectangle(0.4, 0.6, 0.4, 0.6) - rectangle(hx0, hx1, hz0, hz1);
    return 0.5 / std::numbers::pi * std::max(f, 0.0);
}

// A pixel's truth: the mean over 16 x 16 points of it of what its ray sees. Only the floor is lit
// towards the camera: the plate's top is black, the light faces away, and a ray that misses meets
// the sky, which the scene's light leaves off. -1 for pixels whose points do not all land on the
// visible floor (edges of the floor or the plate: this test is about the penumbra).
double pixelTruth(const Camera& camera, uint32_t x, uint32_t y) {
    double sum = 0.0;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            const Ray ray = primaryRay(camera, kSide, kSide, float(x) + (float(i) + 0.5f) / 16.0f,
                                       float(y) + (float(j) + 0.5f) / 16.0f);
            const auto at = [&](double h) { return glm::dvec3(ray.origin) + glm::dvec3(ray.dir) * ((h - ray.origin.y) / double(ray.dir.y)); };
            const glm::dvec3 floor = at(0.0), plate = at(0.3);
            const bool onFloor = ray.dir.y < 0.0f && floor.x > 0.0 && floor.x < 1.0 && floor.z > 0.0 && floor.z < 1.0;
            const bool behindPlate = plate.x > 0.35 && plate.x < 0.65 && plate.z > 0.35 && plate.z < 0.65;
            if (!onFloor || behindPlate) return -1.0;
            sum += floorRadiance(floor.x, floor.z);
        }
    return sum / 256.0;
}

struct PenumbraError {
    size_t pixels = 0;
    double mre = 0.0;    // mean relative error over the penumbra's pixels
    double ratio = 0.0;  // sum of the image over sum of the truth there
};

// The penumbra's pixels: floor pixels whose truth lies between 5 % and 95 % of the unshadowed floor's
// brightest value.
PenumbraError penumbraError(const ImageRGB& image, const Camera& camera) {
    PenumbraError out;
    const double lit = floorRadiance(0.5, 0.02);  // outside every shadow
    double sumImage = 0.0, sumTruth = 0.0;
    for (uint32_t y = 0; y < kSide; ++y)
        for (uint32_t x = 0; x < kSide; ++x) {
            const double truth = pixelTruth(camera, x, y);
            if (!(truth > 0.05 * lit && truth < 0.95 * lit)) continue;
            const double v = image.at(x, y).y;
            out.mre += std::fabs(v - truth) / truth;
            sumImage += v, sumTruth += truth;
            ++out.pixels;
        }
    out.mre /= double(std::max<size_t>(out.pixels, 1));
    out.ratio = sumImage / sumTruth;
    return out;
}

// The default (--spp 4, 16 light samples a pixel, --refine-spp 32) against --refine-spp 0 on the
// penumbra. Measured: 208 pixels, MRE 11.4 % unrefined, 4.6 % refined (4.4 % with every pixel
// refined, --refine-contrast 0; 7.8 % when only the pixels that chose themselves were, without the
// neighbours whose means differ: the penumbra's dark tail, whose four samples all missed the light,
// read 0), image / truth 0.998-1.001. Bounds: MRE under 6 % and under 0.55 of the unrefined one's;
// the sum within 1 % of the truth's (deciding from the first samples biases the pixels it leaves
// alone; a refinement that reused the first samples' numbers or dropped samples moves it). Both
// devices.
TEST(AdaptiveSamples, APenumbraIsCloserToItsClosedFormAndUnbiased) {
    const std::string scene = test::shadowScenePath().string();
    const Camera camera = loadScene(scene).cameras.at(0);
    const std::string common = " --width 64 --height 64 --max-patches 400 --hemicube 64 --sky 0";
    const Rendered plain = test::renderWithStats(scene, "adaptive_penumbra_plain", "--device cpu --refine-spp 0" + common);
    const PenumbraError before = penumbraError(plain.image, camera);
    std::printf("--refine-spp 0: %zu penumbra pixels, MRE %.4f, image / truth %.4f\n", before.pixels, before.mre,
                before.ratio);
    ASSERT_GT(before.pixels, size_t(100));
    for (const std::string device : {"cpu", "gpu"}) {
        const Rendered r = test::renderWithStats(scene, "adaptive_penumbra_" + device, "--device " + device + common);
        ASSERT_FALSE(r.image.rgb.empty()) << device;
        const PenumbraError after = penumbraError(r.image, camera);
        std::printf("%s, --refine-spp 32: %zu pixels refined, penumbra MRE %.4f, image / truth %.4f\n",
                    device.c_str(), r.stats["refined_pixels"].get<size_t>(), after.mre, after.ratio);
        EXPECT_EQ(after.pixels, before.pixels);
        EXPECT_LT(after.mre, 0.06) << device;
        EXPECT_LT(after.mre, 0.55 * before.mre) << device;
        EXPECT_NEAR(after.ratio, 1.0, 0.01) << device;
        EXPECT_EQ(r.stats["refine_spp"].get<uint32_t>(), 32u);
        EXPECT_GT(r.stats["refined_pixels"].get<size_t>(), before.pixels / 2) << device;
    }
}

// The furnaces (every wall E and rho, B = E / (1 - rho) everywhere) have no edge and no shadow:
// what refinement finds there is the light samples' noise. The image mean stays within 0.5 % of
// 1 / (1 - rho) (direct_pixel_test's bound), and the mean per-pixel error does not grow.
TEST(AdaptiveSamples, FurnacesKeepTheirRadiosity) {
    for (auto [name, rho] : {std::tuple{"furnace_50", 0.5}, std::tuple{"furnace_90", 0.9}}) {
        double mrePlain = 0.0;
        for (const uint32_t refine : {0u, 32u}) {
            const Rendered r = test::renderWithStats(
                test::scenePath(std::string(name) + ".gltf").string(), std::string("adaptive_") + name + std::to_string(refine),
                "--width 48 --height 48 --device cpu --max-patches 300 --hemicube 64 --refine-contrast 0.05 --refine-spp " +
                    std::to_string(refine));
            ASSERT_EQ(r.image.width, 48u) << name;
            const auto [ratio, mre] = test::readFurnace(r.image, rho);
            std::printf("%s --refine-spp %u: %zu pixels refined, mean / expected %.5f, mean per-pixel error %.4f\n", name,
                        refine, r.stats["refined_pixels"].get<size_t>(), ratio, mre);
            EXPECT_NEAR(ratio, 1.0, 0.005) << name << " refine " << refine;
            if (refine == 0) {
                mrePlain = mre;
                EXPECT_EQ(r.stats["refined_pixels"].get<size_t>(), 0u);
            } else {
                EXPECT_GT(r.stats["refined_pixels"].get<size_t>(), 0u) << name;
                EXPECT_LT(mre, mrePlain) << name;
            }
        }
    }
}

// The CPU twin traces primary rays at the refined pixels; the device draws its raster pass over the
// whole image at the new points and traces the refined pixels. The same pixels are refined (the
// first samples agree as in antialias_test) and the images agree as there on the mean |difference|
// (1e-3 of the mean). Per pixel: a primary ray and the rasterizer part on a sample that falls on an
// edge (measured: 9 % at one pixel by the light's rim), so at most 2 % of the pixels differ by more
// than 1e-2 of their value plus 1e-4 of the mean, and none by more than two of its 32 samples
// seeing the brightest pixel's radiance.
TEST(AdaptiveSamples, CpuAndGpuRefineTheSamePixelsAlike) {
    const std::string common = " --width 48 --height 48 --max-patches 300 --hemicube 32";
    const std::string scene = test::scenePath("cornell_box.gltf").string();
    const Rendered cpu = test::renderWithStats(scene, "adaptive_cpu", "--device cpu" + common);
    const Rendered gpu = test::renderWithStats(scene, "adaptive_gpu", "--device gpu" + common);
    ASSERT_EQ(cpu.image.rgb.size(), gpu.image.rgb.size());
    ASSERT_FALSE(cpu.image.rgb.empty());
    double mean = 0.0, diff = 0.0, brightest = 0.0, worst = 0.0;
    for (float v : cpu.image.rgb) mean += v / double(cpu.image.rgb.size()), brightest = std::max(brightest, double(v));
    size_t apart = 0;
    for (size_t i = 0; i < cpu.image.rgb.size(); ++i) {
        const double d = std::fabs(double(gpu.image.rgb[i]) - double(cpu.image.rgb[i]));
        diff += d / double(cpu.image.rgb.size());
        worst = std::max(worst, d);
        if (d > 1e-2 * std::fabs(double(cpu.image.rgb[i])) + 1e-4 * mean) ++apart;
    }
    const size_t refined = cpu.stats["refined_pixels"].get<size_t>();
    std::printf("%zu / %zu pixels refined; mean |GPU - CPU| / mean %.2e; %zu channel values apart, worst %.2e of the "
                "brightest\n", refined, gpu.stats["refined_pixels"].get<size_t>(), diff / mean, apart, worst / brightest);
    EXPECT_GT(refined, size_t(48));
    EXPECT_NEAR(double(gpu.stats["refined_pixels"].get<size_t>()), double(refined), 0.01 * double(refined));
    EXPECT_LT(diff / mean, 1e-3);
    EXPECT_LT(apart, cpu.image.rgb.size() / 50);
    EXPECT_LE(worst, 2.0 / 32 * brightest);
}

// The decision: a pixel is refined exactly when a channel's samples differ by more than the
// contrast (max - min > c (max + min)), and never on one sample; a NaN refines rather than hides;
// so are both pixels of a pair of neighbours whose means differ so.
TEST(AdaptiveSamples, ThePixelsChosenAreThoseWhoseSamplesDiffer) {
    const auto image = [](std::initializer_list<float> values) {
        ImageRGB i(uint32_t(values.size()), 1);
        size_t k = 0;
        for (float v : values) i.rgb[3 * k] = i.rgb[3 * k + 1] = i.rgb[3 * k + 2] = v, ++k;
        return i;
    };
    SampleRange range;
    range.add(image({1.0f, 1.0f, 0.0f, 1.0f, 2.0f, 0.0f}));
    EXPECT_TRUE(pixelsToRefine(range, 0.25f).empty());  // one sample
    range.add(image({1.0f, 2.0f, 0.0f, std::nanf(""), 2.5f, 1e-9f}));
    // pixel 1: 1 > 0.25 x 3; pixel 2: all zero; pixel 4: 0.5 < 0.25 x 4.5 but > 0.1 x 4.5; pixel 5:
    // all contrast, but 1e-9 is under 1e-6 of the image's mean (float residue, not light).
    EXPECT_EQ(pixelsToRefine(range, 0.25f), (std::vector<uint32_t>{1, 3}));
    EXPECT_EQ(pixelsToRefine(range, 0.1f), (std::vector<uint32_t>{1, 3, 4}));
    // Neighbours: both pixels of a pair whose means differ by the contrast join the chosen ones (a row
    // 1, 1, 2, 2.1 and a chosen pixel 0: pixels 0, then 1 and 2; 2 and 3 agree).
    EXPECT_EQ(withContrastingNeighbours(std::vector<uint32_t>{0}, image({1.0f, 1.0f, 2.0f, 2.1f}), 0.25f),
              (std::vector<uint32_t>{0, 1, 2}));
    // The new samples are a second set: their seeds start one image past the first set's.
    for (const PixelSample& s : refinementSamples(8)) {
        EXPECT_EQ(directSeedBase(s, 100), 100u);
        EXPECT_EQ(directSlots(s), 8u);
    }
}

// CONVENTIONS.md's command line: bad values are exit 2 naming the option, and nothing is written.
TEST(AdaptiveSamples, BadValuesAreUsageErrors) {
    const auto out = test::scratchDir("adaptive_bad") / "x.exr";
    for (const std::string bad : {"--refine-spp -1", "--refine-spp x", "--refine-spp 5000", "--refine-contrast -0.1",
                                  "--refine-contrast 2", "--refine-contrast nan"}) {
        const auto r = test::runLuz("render " + bad + " -o " + out.string());
        EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.output;
        EXPECT_NE(r.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.output;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace luz
