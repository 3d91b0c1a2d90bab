// Antialiased pixels (issue 18 item 4): a pixel is a camera's, the light over its area (a box
// filter), `luz render --spp N` sampling it at N Hammersley points (render/raster/subpixel.h) and `luz
// reference` with stratified random paths. Tests: a straight emitter edge of known slope reads the
// covered area fraction x L_e within the bound the point set gives; at --spp 1 it reads 0 or L_e;
// the raster pass's shifted projection puts each visibility sample on the ray through its subpixel
// point; CPU and device agree at --spp 4 as at 1; the reference converges to the same fractions;
// the furnaces, which have no edges, read 1 / (1 - rho) at any --spp; --refine-spp's new samples
// bring the edge pixels within the bound of their own count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "pathtrace/path_tracer.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "render/camera_math.h"
#include "render/output/exr_io.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "render/raster/subpixel.h"
#include "scene/gltf_loader.h"
#include "support/furnace_reading.h"
#include "support/gltf_writer.h"
#include "support/radiosity_system.h"
#include "support/render_run.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

constexpr uint32_t kSide = 64;           // the edge images are kSide x kSide
constexpr float kYfov = 0.8f;            // radians
constexpr float kDistance = 5.0f;        // camera on +z, the emitter in the plane z = 0
constexpr float kEdgeX = 0.013f;         // the edge's x at y = 0, metres (an arbitrary phase)
constexpr float kEdgeSlope = 1.0f / 32;  // its x moves 1/32 m per metre of y: 1/32 pixel per row

// A camera-facing emitter (L_e = 1, black: it reflects nothing) right of the line
// x = kEdgeX + kEdgeSlope y; nothing else, so the rest of the image is black. veiled: behind a
// one-sided plate that faces away from the camera (at z = 1, over the whole view), which the
// raster pass culls, so the image is the same.
std::filesystem::path edgeScene(bool veiled = false) {
    const auto path = test::scratchDir(veiled ? "antialias_edge_scene_veiled" : "antialias_edge_scene") / "edge.gltf";
    test::GltfMesh quad;
    const auto edge = [](float y) { return kEdgeX + kEdgeSlope * y; };
    quad.positions = {{edge(-3.0f), -3.0f, 0.0f}, {3.0f, -3.0f, 0.0f}, {3.0f, 3.0f, 0.0f}, {edge(3.0f), 3.0f, 0.0f}};
    quad.indices = {0, 1, 2, 0, 2, 3};  // counter-clockwise seen from +z
    quad.baseColor = glm::vec3(0.0f);
    quad.emissive = glm::vec3(1.0f);
    test::GltfCamera camera;
    camera.eye = {0.0f, 0.0f, kDistance};
    camera.target = {0.0f, 0.0f, 0.0f};
    camera.yfov = kYfov;
    std::vector<test::GltfMesh> meshes{quad};
    if (veiled) {
        test::GltfMesh veil;
        veil.positions = {{-3.0f, -3.0f, 1.0f}, {-3.0f, 3.0f, 1.0f}, {3.0f, 3.0f, 1.0f}, {3.0f, -3.0f, 1.0f}};
        veil.indices = {0, 1, 2, 0, 2, 3};  // clockwise seen from +z: it faces -z, away from the camera
        veil.baseColor = glm::vec3(0.5f);
        meshes.push_back(veil);
    }
    test::writeFile(path, test::gltfScene(meshes, camera));
    return path;
}

// The fraction of pixel (x, y) (row 0 at the top) the emitter covers, from the pinhole's
// projection of a plane parallel to the image: X -> W/2 (1 + X / (d tan(fov/2))), Y -> H/2 (1 - Y /
// (d tan(fov/2))) with a square image, so the edge is the straight line u = e(v) in pixels.
// Integrated over v by the midpoint rule (4 096 steps: exact to ~1e-7 for this piecewise-linear
// integrand).
double coveredFraction(uint32_t x, uint32_t y) {
    const double scale = double(kSide) / (2.0 * kDistance * std::tan(0.5 * kYfov));  // pixels per metre
    const auto edgeU = [&](double v) {  // the edge's pixel column at pixel row v
        const double worldY = (0.5 * kSide - v) / scale;
        return 0.5 * kSide + scale * (kEdgeX + kEdgeSlope * worldY);
    };
    const int steps = 4096;
    double sum = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double v = y + (i + 0.5) / steps;
        sum += std::clamp(double(x) + 1.0 - edgeU(v), 0.0, 1.0);
    }
    return sum / steps;
}

ImageRGB renderEdge(const std::string& tag, const std::string& args) {
    const auto dir = test::scratchDir("antialias_" + tag);
    const auto r = test::runLuz("render " + edgeScene().string() + " --quiet --width 64 --height 64 --max-patches 50 "
                                "--hemicube 32 -o " + (dir / "i.exr").string() + " " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return r.exitCode == 0 ? readExr(dir / "i.exr") : ImageRGB();
}

// The edge's pixels: every pixel that is neither empty nor full, at least a 64th from both.
template <typename F>
size_t forEdgePixels(F&& f) {
    size_t n = 0;
    for (uint32_t y = 0; y < kSide; ++y)
        for (uint32_t x = 0; x < kSide; ++x) {
            const double c = coveredFraction(x, y);
            if (c > 1.0 / 64 && c < 1.0 - 1.0 / 64) f(x, y, c), ++n;
        }
    return n;
}

// --spp 16 against the covered fraction. The bound, from the sample count alone: the Hammersley
// set puts one sample in each of N columns of width 1/N (x_k = (k + 1/2) / N). Across one pixel the
// edge's column moves by s = 1/32 pixel (u from e0 to e0 + s), so a sample at u_k is covered when
// u_k > e0 + s and only if u_k > e0: the covered count over N lies in [N (1 - e0 - s) - 1/2,
// N (1 - e0) + 1/2] (clamped to [0, N]), the covered area in [1 - e0 - s, 1 - e0]; they differ by at
// most s + 1 / (2N) = 1/32 + 1/32 = 0.0625 of L_e. Float noise on top: 1e-4.
// At --spp 1 (the pixel centre) the pixel is 0 or L_e, so an edge pixel with 1/4 < c < 3/4 misses
// its area by more than the bound: the test sees the difference.
TEST(Antialias, StraightEdgeReadsItsCoveredFraction) {
    const uint32_t n = 16;
    const double bound = kEdgeSlope + 1.0 / (2.0 * n) + 1e-4;
    for (const std::string device : {"cpu", "gpu"}) {
        const ImageRGB aa = renderEdge("edge16_" + device, "--spp 16 --device " + device);
        const ImageRGB one = renderEdge("edge1_" + device, "--spp 1 --device " + device);
        ASSERT_EQ(aa.width, kSide) << device;
        ASSERT_EQ(one.width, kSide) << device;
        double worst = 0.0, worstOne = 0.0, signedSum = 0.0;
        size_t middle = 0;
        const size_t edgePixels = forEdgePixels([&](uint32_t x, uint32_t y, double c) {
            for (int ch = 0; ch < 3; ++ch) {
                const double v = aa.rgb[3 * (size_t(y) * kSide + x) + ch];
                worst = std::max(worst, std::fabs(v - c));
                signedSum += v - c;
                const double centre = one.rgb[3 * (size_t(y) * kSide + x) + ch];
                EXPECT_TRUE(std::fabs(centre) < 1e-4 || std::fabs(centre - 1.0) < 1e-4)
                    << device << " pixel " << x << "," << y << " reads " << centre << " at --spp 1";
                worstOne = std::max(worstOne, std::fabs(centre - c));
            }
            if (c > 0.25 && c < 0.75) ++middle;
        });
        // The whole-pixel region: away from the edge nothing changes with --spp.
        double far = 0.0;
        for (uint32_t y = 0; y < kSide; ++y)
            for (uint32_t x = 0; x < kSide; ++x) {
                const double c = coveredFraction(x, y);
                if (c == 0.0 || c == 1.0) far = std::max(far, double(std::fabs(aa.at(x, y).x - float(c))));
            }
        std::printf("%s: %zu edge pixels (%zu with 1/4 < c < 3/4): --spp 16 worst |L - c L_e| %.4f (bound %.4f), "
                    "mean signed %.2e; --spp 1 worst %.4f\n",
                    device.c_str(), edgePixels, middle, worst, bound, signedSum / double(3 * edgePixels), worstOne);
        ASSERT_GE(edgePixels, size_t(kSide / 2));  // one or two per row, but for the near-empty and near-full
        ASSERT_GT(middle, size_t(kSide / 4));
        EXPECT_LE(worst, bound) << device;
        EXPECT_GT(worstOne, 0.25) << device << ": the centre-sampled image must show the staircase";
        EXPECT_LT(far, 1e-4) << device;
    }
}

// --refine-spp (render/adaptive_samples.h) at the default --spp 4: an edge pixel whose four samples
// disagree takes 32 new ones, so its bound is s + 1 / (2 x 32) = 0.047 of L_e (the straight-edge
// test's argument), where the four alone allow s + 1/8 = 0.156. The four Hammersley columns are at
// 1/8 ... 7/8, so every pixel the edge crosses between s + 1/8 and 7/8 - s of its width has a
// covered and an uncovered sample: those pixels (1/8 + 2s < c < 7/8 - 2s) must be refined and
// within the bound; with --refine-spp 0 some of them are off by more. Only pixels the edge touches
// and the neighbours whose means differ are refined (nothing else in the image differs), and away
// from it nothing changes (a refined neighbour's 32 samples all see what its 4 did). The same
// behind a plate that faces away from the camera: the raster pass culls it, and so must the CPU
// twin's primary rays (before, they stopped at its back, black, and the refined pixels went dark).
TEST(Antialias, RefinedEdgePixelsReadTheirCoveredFraction) {
    const double bound = kEdgeSlope + 1.0 / (2.0 * 32) + 1e-4;
    const ImageRGB plain = renderEdge("edge4_plain", "--spp 4 --refine-spp 0 --device cpu");
    ASSERT_EQ(plain.width, kSide);
    for (const std::string device : {"cpu", "gpu", "cpu veiled"}) {
        const bool veiled = device == "cpu veiled";
        const test::Rendered r = test::renderWithStats(edgeScene(veiled).string(), "antialias_edge4_" + device.substr(0, 3),
                                                       "--width 64 --height 64 --max-patches 50 --hemicube 32 --spp 4 "
                                                       "--device " + device.substr(0, 3));
        ASSERT_EQ(r.image.width, kSide) << device;
        double worst = 0.0, worstPlain = 0.0, far = 0.0;
        size_t mustRefine = 0, touched = 0;
        const auto crossed = [](int x, int y) {
            if (x < 0 || y < 0 || x >= int(kSide) || y >= int(kSide)) return false;
            const double c = coveredFraction(uint32_t(x), uint32_t(y));
            return c > 0.0 && c < 1.0;
        };
        for (uint32_t y = 0; y < kSide; ++y)
            for (uint32_t x = 0; x < kSide; ++x) {
                const double c = coveredFraction(x, y);
                const int i = int(x), j = int(y);
                if (crossed(i, j) || crossed(i - 1, j) || crossed(i + 1, j) || crossed(i, j - 1) || crossed(i, j + 1))
                    ++touched;
                if (c == 0.0 || c == 1.0) far = std::max(far, double(std::fabs(r.image.at(x, y).x - float(c))));
                if (!(c > 1.0 / 8 + 2 * kEdgeSlope && c < 7.0 / 8 - 2 * kEdgeSlope)) continue;
                ++mustRefine;
                worst = std::max(worst, std::fabs(double(r.image.at(x, y).x) - c));
                worstPlain = std::max(worstPlain, std::fabs(double(plain.at(x, y).x) - c));
            }
        const size_t refined = r.stats["refined_pixels"].get<size_t>();
        std::printf("%s: %zu pixels the edge crosses mid-pixel, worst |L - c L_e| %.4f refined (bound %.4f), %.4f with "
                    "--refine-spp 0; %zu refined of %zu the edge crosses or borders\n",
                    device.c_str(), mustRefine, worst, bound, worstPlain, refined, touched);
        ASSERT_GT(mustRefine, size_t(kSide / 2));
        EXPECT_LE(worst, bound) << device;
        EXPECT_GT(worstPlain, bound) << "the four samples alone must miss the bound somewhere";
        EXPECT_GE(refined, mustRefine) << device;
        EXPECT_LE(refined, touched) << device;
        EXPECT_LT(far, 1e-4) << device;
    }
}

// The raster pass drawn at a subpixel offset: each pixel's visible point (its visibility sample's
// triangle at its barycentrics) projects, through the unshifted camera, to the pixel's point
// (x + o.x, y + o.y), as the ray pass's primary ray passes through it. Bound: the rasterizer's
// fixed-point sample grid (8 subpixel bits on lavapipe, 1/256 pixel) and float barycentrics, well
// under 0.01 pixel; a shift of the wrong sign or size misses by 2 |o - 1/2| >= 0.2 pixel here.
TEST(Antialias, ShiftedRasterSamplesItsSubpixelPoint) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, meshing);
    const std::vector<glm::dvec3> B(mesh.size(), glm::dvec3(0.1));
    const RasterMesh rasterMesh = makeRasterMesh(scene, mesh, vertexRadiosity(mesh, B));
    vk::Context context(test::validatedContext());
    const uint32_t w = 40, h = 30;
    GouraudRaster raster(context, w, h);
    raster.upload(rasterMesh);
    const Camera camera = scene.cameras.at(0);
    const glm::mat4 clip = clipFromWorld(camera, float(w) / float(h), scene.bounds.diagonal());
    for (const glm::vec2 offset : {glm::vec2(0.1f, 0.8f), glm::vec2(0.9f, 0.3f), glm::vec2(0.5f)}) {
        raster.draw(camera, scene.bounds.diagonal(), nullptr, offset);
        double worst = 0.0;
        size_t hits = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const VisibilitySample& s = raster.visibility()[size_t(y) * w + x];
                if (!s.hit()) continue;
                ++hits;
                const glm::vec3 p0 = rasterMesh.vertices[3 * s.triangle].position,
                                p1 = rasterMesh.vertices[3 * s.triangle + 1].position,
                                p2 = rasterMesh.vertices[3 * s.triangle + 2].position;
                const glm::vec4 c = clip * glm::vec4((1.0f - s.u - s.v) * p0 + s.u * p1 + s.v * p2, 1.0f);
                const glm::vec2 pixel((c.x / c.w + 1.0f) * 0.5f * float(w), (c.y / c.w + 1.0f) * 0.5f * float(h));
                worst = std::max(worst, double(glm::length(pixel - (glm::vec2(x, y) + offset))));
            }
        std::printf("offset (%.2f, %.2f): %zu pixels, worst distance to the subpixel point %.2e pixels\n", offset.x,
                    offset.y, hits, worst);
        EXPECT_GT(hits, size_t(w * h / 2));
        EXPECT_LT(worst, 0.01) << offset.x << "," << offset.y;
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// The reference's pixels converge to the covered fraction too. 256 paths per pixel in 16 x 16
// strata, each through a uniform point of its stratum: only the strata the edge crosses (at most 2
// per stratum row, 32 in all, as the edge moves 1/32 pixel down the pixel) are uncertain, each a
// Bernoulli of variance at most 1/4, so a pixel's standard deviation is at most sqrt(32 / 4) / 256
// = 0.011 of L_e. Bounds: 5 of it per pixel, and 5 of it / sqrt(pixels) on the mean signed error.
// A centre-sampled reference reads 0 or L_e and misses the middle pixels by over 0.25.
TEST(Antialias, ReferenceConvergesToCoveredFraction) {
    const Scene scene = loadScene(edgeScene());
    PathTraceOptions options;
    options.samplesPerPixel = 256;
    const PathTraceImage image = PathTracer(scene, options).render(scene.cameras.at(0), kSide, kSide);
    const double sigma = std::sqrt(32.0 / 4.0) / 256.0;
    double worst = 0.0, signedSum = 0.0;
    const size_t edgePixels = forEdgePixels([&](uint32_t x, uint32_t y, double c) {
        const double v = image.radiance.at(x, y).x;
        worst = std::max(worst, std::fabs(v - c));
        signedSum += v - c;
    });
    const double meanSigned = signedSum / double(edgePixels);
    std::printf("reference, %zu edge pixels: worst |L - c L_e| %.4f (bound %.4f), mean signed %.2e (bound %.2e)\n",
                edgePixels, worst, 5.0 * sigma, meanSigned, 5.0 * sigma / std::sqrt(double(edgePixels)));
    ASSERT_GE(edgePixels, size_t(kSide / 2));
    EXPECT_LE(worst, 5.0 * sigma);
    EXPECT_LE(std::fabs(meanSigned), 5.0 * sigma / std::sqrt(double(edgePixels)));
    // Every pixel the emitter touches is in the mask (any camera ray of the 16 sees it).
    const std::vector<uint8_t> mask = emitterPixels(scene, scene.cameras.at(0), kSide, kSide);
    forEdgePixels([&](uint32_t x, uint32_t y, double c) {
        if (c > 0.1) EXPECT_EQ(mask[size_t(y) * kSide + x], 1) << x << "," << y;
    });
}

using test::Rendered;

Rendered render(const std::string& scene, const std::string& tag, const std::string& args) {
    return test::renderWithStats(scene, "antialias_" + tag, args);
}

// An unlit block on a floor under the default sky: the sky's visibility rays, stratified.
std::filesystem::path skyBlockScene() {
    test::GltfCamera camera;
    camera.eye = {2.0f, 2.5f, 3.0f};
    const auto path = test::scratchDir("antialias_sky_scene") / "sky.gltf";
    test::writeFile(path, test::gltfScene({test::quadY(-2.0f, -2.0f, 2.0f, 2.0f, 0.0f, true, glm::vec3(0.7f)),
                                           test::box({-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, false, glm::vec3(0.6f))},
                                          camera));
    return path;
}

// Both devices sample the same subpixel points with the same seeds and share the pixel's light
// samples out over them alike (the emitter's points and cosine rays on the Cornell box, the sky's
// rays on the block): at --spp 4 they agree per pixel as at --spp 1 (direct_pixel_test's bound on
// the mean |difference|, 1e-3 of the mean, and per pixel within 1e-2 of the pixel's own value plus
// 1e-4 of the mean, for the float order of the two tracers' sums; measured far below both), and
// trace the same number of shadow rays.
TEST(Antialias, CpuAndGpuAgreeWithSubpixelSamples) {
    for (const std::string scene : {test::scenePath("cornell_box.gltf").string(), skyBlockScene().string()})
        for (const uint32_t spp : {1u, 4u}) {
            const std::string name = std::filesystem::path(scene).stem().string() + "_" + std::to_string(spp);
            // --refine-spp 0: the refinement's first hits come from primary rays on the CPU and from the
            // raster pass on the device, which part on a few edge samples, and their trees with them
            // (adaptive_samples_test compares the refined images).
            const std::string common = " --width 48 --height 48 --max-patches 300 --hemicube 32 --refine-spp 0 --spp " +
                                       std::to_string(spp);
            const Rendered cpu = render(scene, name + "_cpu", "--device cpu" + common);
            const Rendered gpu = render(scene, name + "_gpu", "--device gpu" + common);
            ASSERT_EQ(cpu.image.rgb.size(), gpu.image.rgb.size());
            ASSERT_FALSE(cpu.image.rgb.empty());
            double mean = 0.0, diff = 0.0, worst = 0.0;
            for (float v : cpu.image.rgb) mean += v / double(cpu.image.rgb.size());
            for (size_t i = 0; i < cpu.image.rgb.size(); ++i) {
                const double d = std::fabs(double(gpu.image.rgb[i]) - double(cpu.image.rgb[i]));
                diff += d / double(cpu.image.rgb.size());
                worst = std::max(worst, d / (std::fabs(double(cpu.image.rgb[i])) + 1e-2 * mean));
            }
            std::printf("%s: mean |GPU - CPU| / mean %.2e, worst per pixel %.2e; spp in the stats %d / %d\n",
                        name.c_str(), diff / mean, worst, cpu.stats["spp"].get<int>(), gpu.stats["spp"].get<int>());
            EXPECT_LT(diff / mean, 1e-3) << name;
            EXPECT_LT(worst, 1e-2) << name;
            EXPECT_EQ(cpu.stats["spp"].get<uint32_t>(), spp);
            EXPECT_EQ(gpu.stats["spp"].get<uint32_t>(), spp);
            EXPECT_EQ(cpu.stats["direct_shadow_rays"], gpu.stats["direct_shadow_rays"]) << name;
        }
}

// An image with no edges: the furnaces read 1 / (1 - rho) at every --spp, with
// direct_pixel_test's bounds (image mean within 0.5 %, mean per-pixel error 4 % / 2 %). The subpixel
// samples share the pixel's 16 light samples as one stratified set (shared/direct_sampling.h), so
// with nothing for the samples to resolve the Monte Carlo part is that of --spp 1's one set of 16:
// the per-pixel error within 5 % of --spp 1's (measured equal to 3 digits; four independent sets
// of four, the layout before, read 1.17-1.26x it: 2.7-2.8 % and 1.0-1.1 % against 2.3 % and 0.87 %).
TEST(Antialias, FurnacesAreUnchangedBySubpixelSamples) {
    for (auto [name, rho, mreBound] : {std::tuple{"furnace_50", 0.5, 0.04}, std::tuple{"furnace_90", 0.9, 0.02}}) {
        double mreOne = 0.0;
        for (const uint32_t spp : {1u, 2u, 4u}) {
            const Rendered r = render(test::scenePath(std::string(name) + ".gltf").string(),
                                      std::string(name) + "_" + std::to_string(spp),
                                      "--width 48 --height 48 --device cpu --max-patches 300 --hemicube 64 --spp " +
                                          std::to_string(spp));
            ASSERT_EQ(r.image.width, 48u) << name;
            const auto [ratio, mre] = test::readFurnace(r.image, rho);
            std::printf("%s --spp %u: mean / expected %.5f, mean per-pixel error %.4f\n", name, spp, ratio, mre);
            EXPECT_NEAR(ratio, 1.0, 0.005) << name << " spp " << spp;
            EXPECT_LT(mre, mreBound) << name << " spp " << spp;
            if (spp == 1) mreOne = mre;
            else EXPECT_LT(mre, 1.05 * mreOne) << name << " spp " << spp << ": noisier than one set of the pixel's samples";
        }
    }
}

// CONVENTIONS.md's command line: a bad --spp is exit 2 with a message naming it.
TEST(Antialias, BadSppIsAUsageError) {
    for (const std::string bad : {"0", "-1", "x", "1.5", "100000"}) {
        const auto r = test::runLuz("render --spp " + bad + " -o " + (test::scratchDir("antialias_bad") / "x.exr").string());
        EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.output;
        EXPECT_NE(r.output.find("--spp"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(std::filesystem::exists(test::scratchDir("antialias_bad") / "x.exr"));
}

// The subpixel set: sample 0 alone is the centre; for a power of two N both projections are the N
// column centres (k + 1/2) / N (the property the edge test's bound rests on).
TEST(Antialias, HammersleySetIsStratified) {
    EXPECT_EQ(subpixelSamples(1).at(0).offset, glm::vec2(0.5f));
    for (const uint32_t n : {2u, 4u, 8u, 16u, 64u}) {
        std::vector<int> columns(n, 0), rows(n, 0);
        for (const PixelSample& s : subpixelSamples(n)) {
            const double cx = s.offset.x * n - 0.5, cy = s.offset.y * n - 0.5;
            EXPECT_NEAR(cx, std::round(cx), 1e-4) << n;
            EXPECT_NEAR(cy, std::round(cy), 1e-4) << n;
            ++columns.at(size_t(std::lround(cx))), ++rows.at(size_t(std::lround(cy)));
        }
        for (uint32_t k = 0; k < n; ++k) {
            EXPECT_EQ(columns[k], 1) << n;
            EXPECT_EQ(rows[k], 1) << n;
        }
    }
}

}  // namespace
}  // namespace luz
