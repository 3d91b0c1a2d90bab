// The path-traced ground truth (pathtrace/path_tracer.h) against closed forms: the furnaces'
// L_e / (1 - rho), and the irradiance pi L_e r^2 / (r^2 + h^2) under a coaxial emitting disc, each
// within the tracer's own standard error; plus determinism and the `luz reference` command line.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "metrics/form_factor_error.h"
#include "pathtrace/path_tracer.h"
#include "radiosity/form_factors/analytic_form_factor.h"
#include "raytrace/whitted_cpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

// Image mean over all pixels and channels, and its standard error (pixels are independent).
struct MeanEstimate {
    double mean = 0.0, standardError = 0.0;
};
MeanEstimate imageMean(const PathTraceImage& image) {
    const size_t n = image.radiance.rgb.size();
    double sum = 0.0, variance = 0.0;
    for (size_t i = 0; i < n; ++i) {
        sum += image.radiance.rgb[i];
        variance += double(image.standardError.rgb[i]) * image.standardError.rgb[i];
    }
    // The three channels of a pixel share their paths (grey furnace: identical), so their errors
    // add linearly, not in quadrature: count each pixel's variance 3 x 3 = 9 times over, not 3.
    return {sum / double(n), std::sqrt(3.0 * variance) / double(n)};
}

// The furnace: a closed cube whose every face emits L_e = 1 and reflects rho: L = 1 / (1 - rho)
// everywhere. Tolerance: 4 standard errors of the image mean, plus a bias bound of 1e-4 relative
// for float rounding of the path weight (rho / mean(rho) is 1 to an ulp, over ~1 / (1 - rho)
// hits) and the 10 000-hit cap (reached with probability rho^10000 < 1e-43 at rho = 0.99).
void checkFurnace(const char* name, double rho, uint32_t size, uint32_t samples) {
    const Scene scene = loadScene(test::scenePath(name));
    PathTraceOptions options;
    options.samplesPerPixel = samples;
    const PathTracer tracer(scene, options);
    const PathTraceImage image = tracer.render(scene.cameras.at(0), size, size);
    const MeanEstimate m = imageMean(image);
    const double exact = 1.0 / (1.0 - rho);
    std::printf("%s: mean %.5f exact %.5f, standard error %.5f (%.2f %%), %.3g rays\n", name, m.mean, exact,
                m.standardError, 100.0 * m.standardError / exact, double(image.rays));
    EXPECT_GT(m.standardError, 0.0) << name;
    EXPECT_LT(m.standardError, 0.05 * exact) << name << ": too few samples for the test to mean anything";
    EXPECT_NEAR(m.mean, exact, 4.0 * m.standardError + 1e-4 * exact) << name;
    for (size_t i = 0; i < image.radiance.rgb.size(); ++i)
        ASSERT_TRUE(std::isfinite(image.radiance.rgb[i]) && std::isfinite(image.standardError.rgb[i])) << name;
}

TEST(Reference, Furnace50) { checkFurnace("furnace_50.gltf", 0.5, 8, 256); }
TEST(Reference, Furnace90) { checkFurnace("furnace_90.gltf", 0.9, 8, 256); }
TEST(Reference, Furnace99) { checkFurnace("furnace_99.gltf", 0.99, 4, 256); }

// A small one-sided (black-backed) diffuse patch at the origin facing +y, under a coaxial disc of
// radius r at height h facing down, emitting L_e; nothing else. The disc is a fan of `sectors`
// triangles (an inscribed regular polygon).
Scene discScene(float r, float h, uint32_t sectors, float emitted, float rho) {
    Scene s;
    s.source = "disc_over_patch (made in the test)";
    Material light;
    light.name = "disc";
    light.rho = glm::vec3(0.0f);
    light.emittedRadiance = glm::vec3(emitted);
    Material patch;
    patch.name = "patch";
    patch.rho = glm::vec3(rho);
    s.materials = {light, patch};
    TriangleMesh disc;
    disc.material = 0;
    disc.positions.push_back({0.0f, h, 0.0f});
    for (uint32_t k = 0; k < sectors; ++k) {
        const double a = 2.0 * kPi * k / sectors;
        disc.positions.push_back({float(r * std::cos(a)), h, float(r * std::sin(a))});
    }
    for (uint32_t k = 0; k < sectors; ++k) {
        // Angles run from +x to +z: (centre, this, next) is counter-clockwise seen from below.
        disc.indices.insert(disc.indices.end(), {0u, 1 + k, 1 + (k + 1) % sectors});
    }
    TriangleMesh square;
    square.material = 1;
    const float a = 0.01f;  // 2 cm square, front +y
    square.positions = {{-a, 0.0f, -a}, {-a, 0.0f, a}, {a, 0.0f, a}, {a, 0.0f, -a}};
    square.indices = {0, 1, 2, 0, 2, 3};
    s.meshes = {disc, square};
    for (const auto& m : s.meshes)
        for (const auto& p : m.positions) s.bounds.extend(p);
    return s;
}

// Irradiance at the patch centre, E = pi L / rho from the radiance the patch reflects, against
// pi L_e r^2 / (r^2 + h^2) (Howell B-13). Tolerance: 4 standard errors, plus the tessellation
// error (the 256-gon's exact point factor, by Lambert's contour integral, against the disc's:
// computed here, ~1e-4 relative: an inscribed n-gon has (2 pi / n)^2 / 6 less area), plus 1e-4
// relative for the ray-origin offset (1.5e-5 m up: dE/E = 2 h dh / (r^2 + h^2) = 5e-5) and
// float rounding.
TEST(Reference, IrradianceUnderCoaxialDisc) {
    const float r = 0.3f, h = 0.4f, emitted = 2.0f, rho = 0.5f;
    const uint32_t sectors = 256;
    const Scene scene = discScene(r, h, sectors, emitted, rho);
    const double exactDisc = kPi * emitted * howellPointToCoaxialDisc(r, h);
    double polygonFactor = 0.0;
    const auto& disc = scene.meshes[0];
    for (size_t k = 0; k < disc.indices.size(); k += 3) {
        const glm::dvec3 tri[3] = {glm::dvec3(disc.positions[disc.indices[k]]),
                                   glm::dvec3(disc.positions[disc.indices[k + 1]]),
                                   glm::dvec3(disc.positions[disc.indices[k + 2]])};
        polygonFactor += pointToPolygonFormFactor(glm::dvec3(0.0), glm::dvec3(0, 1, 0), tri);
    }
    const double exactPolygon = kPi * emitted * polygonFactor;
    const double tessellation = std::abs(exactPolygon - exactDisc);
    std::printf("disc: exact %.6f, %u-gon %.6f (tessellation error %.2e relative)\n", exactDisc, sectors, exactPolygon,
                tessellation / exactDisc);
    EXPECT_LT(tessellation / exactDisc, 2e-4);
    const Ray ray{{0.0f, 0.1f, 0.0f}, {0.0f, -1.0f, 0.0f}, 0.0f, kRayInfinity};
    for (LightSampling mode : {LightSampling::mis, LightSampling::lightOnly, LightSampling::bsdfOnly}) {
        PathTraceOptions options;
        options.samplesPerPixel = 1u << 15;
        options.lightSampling = mode;
        const PathTracer tracer(scene, options);
        const PixelEstimate e = tracer.estimate(ray, 7);
        const double irradiance = kPi * e.mean.x / rho, se = kPi * e.standardError.x / rho;
        const char* name = mode == LightSampling::mis ? "mis" : mode == LightSampling::lightOnly ? "light" : "bsdf";
        std::printf("disc (%s): E %.6f +- %.6f, exact %.6f (%.2f standard errors off)\n", name, irradiance, se,
                    exactDisc, std::abs(irradiance - exactDisc) / se);
        EXPECT_GT(se, 0.0) << name;
        EXPECT_LT(se, 0.02 * exactDisc) << name;
        EXPECT_NEAR(irradiance, exactDisc, 4.0 * se + tessellation + 1e-4 * exactDisc) << name;
    }
}

// Next-event estimation with MIS must beat BSDF sampling alone on the disc (that is its point).
TEST(Reference, MisReducesVarianceUnderDisc) {
    const Scene scene = discScene(0.3f, 0.4f, 256, 2.0f, 0.5f);
    const Ray ray{{0.0f, 0.1f, 0.0f}, {0.0f, -1.0f, 0.0f}, 0.0f, kRayInfinity};
    PathTraceOptions options;
    options.samplesPerPixel = 4096;
    const double mis = PathTracer(scene, options).estimate(ray, 1).standardError.x;
    options.lightSampling = LightSampling::bsdfOnly;
    const double bsdf = PathTracer(scene, options).estimate(ray, 1).standardError.x;
    EXPECT_LT(mis, 0.5 * bsdf);
}

// A mirror path: camera -> one-sided metal (k_r = 0.8) -> emitter: the Whitted pass gives exactly
// k_r L_e = 1.6. The path tracer continues at the mirror with probability 0.8 (roulette by albedo)
// at weight 1, so it must agree within 4 of its standard errors (plus 1e-5 for float rounding).
TEST(Reference, MirrorPathMatchesWhitted) {
    Scene s = discScene(0.3f, 0.4f, 64, 2.0f, 0.5f);
    s.materials[1].rho = glm::vec3(0.0f);
    s.materials[1].metalReflectance = glm::vec3(0.8f);
    PathTraceOptions options;
    options.samplesPerPixel = 4096;
    const PathTracer tracer(s, options);
    const Ray ray{{0.005f, 0.1f, 0.0f}, glm::normalize(glm::vec3(-0.005f, -0.1f, 0.0f)), 0.0f, kRayInfinity};
    const PixelEstimate e = tracer.estimate(ray, 3);
    EXPECT_GT(e.standardError.x, 0.0);
    EXPECT_NEAR(e.mean.x, 0.8 * 2.0, 4.0 * e.standardError.x + 1e-5);
}

// Punctual lights are delta lights found by next-event estimation only: a point light of intensity
// I at height d over the patch gives radiance rho / pi I / d^2 exactly (the patch's bounce escapes,
// so there is no variance), a directional light rho / pi E cos(theta); a blocker's back occludes.
TEST(Reference, PunctualLightsByNextEvent) {
    Scene s = discScene(0.3f, 0.4f, 16, 2.0f, 0.5f);
    s.meshes.erase(s.meshes.begin());  // no area light
    PunctualLight point;
    point.type = LightType::point;
    point.position = {0.0f, 0.25f, 0.0f};
    point.intensity = glm::vec3(3.0f);
    s.lights = {point};
    PathTraceOptions options;
    options.samplesPerPixel = 64;
    const Ray ray{{0.003f, 0.1f, 0.0f}, glm::normalize(glm::vec3(-0.003f, -0.1f, 0.0f)), 0.0f, kRayInfinity};
    {
        const PixelEstimate e = PathTracer(s, options).estimate(ray, 5);
        const double exact = 0.5 / kPi * 3.0 / (0.25 * 0.25);
        EXPECT_NEAR(e.mean.x, exact, 1e-5 * exact);
        EXPECT_LT(e.standardError.x, 1e-5 * exact);
    }
    PunctualLight sun;
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(1.0f, -1.0f, 0.0f));  // 45 degrees
    sun.intensity = glm::vec3(2.0f);
    s.lights = {sun};
    {
        const PixelEstimate e = PathTracer(s, options).estimate(ray, 5);
        const double exact = 0.5 / kPi * 2.0 * std::sqrt(0.5);
        EXPECT_NEAR(e.mean.x, exact, 1e-5 * exact);
    }
    // A one-sided blocker between the point light and the patch, facing up (its back towards the patch).
    s.lights = {point};
    TriangleMesh blocker;
    blocker.material = 1;
    blocker.positions = {{-0.1f, 0.2f, -0.1f}, {-0.1f, 0.2f, 0.1f}, {0.1f, 0.2f, 0.1f}, {0.1f, 0.2f, -0.1f}};
    blocker.indices = {0, 1, 2, 0, 2, 3};
    s.meshes.push_back(blocker);
    const Ray below{{0.003f, 0.1f, 0.0f}, glm::normalize(glm::vec3(-0.003f, -0.1f, 0.0f)), 0.0f, kRayInfinity};
    EXPECT_EQ(PathTracer(s, options).estimate(below, 5).mean.x, 0.0);
}

// The Whitted pass's highlight at a mirror, point light straight above the viewer (H = N, theta 0):
// k_r (n + 1) / (8 pi) I / d^2 (shared/punctual.h), n the exponent of roughness 0; the mirror's own
// reflection escapes, so the estimate is exact (1e-4 relative for float rounding).
TEST(Reference, PunctualHighlightMatchesWhittedModel) {
    Scene s = discScene(0.3f, 0.4f, 16, 2.0f, 0.5f);
    s.meshes.erase(s.meshes.begin());
    s.materials[1].rho = glm::vec3(0.0f);
    s.materials[1].metalReflectance = glm::vec3(0.8f);
    s.materials[1].roughness = 0.0f;
    PunctualLight point;
    point.position = {0.0f, 0.25f, 0.0f};
    point.intensity = glm::vec3(3.0f);
    s.lights = {point};
    PathTraceOptions options;
    options.samplesPerPixel = 16;
    const Ray ray{{0.0f, 0.1f, 0.0f}, {0.0f, -1.0f, 0.0f}, 0.0f, kRayInfinity};
    const double n = shared::highlightExponent(0.0f);
    const double exact = 0.8 * (n + 1.0) / (8.0 * kPi) * 3.0 / (0.25 * 0.25);
    EXPECT_NEAR(PathTracer(s, options).estimate(ray, 2).mean.x, exact, 1e-4 * exact);
}

TEST(Reference, ImageIndependentOfThreadCount) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    PathTraceOptions options;
    options.samplesPerPixel = 8;
    const PathTracer tracer(scene, options);
    PathTraceImage one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = tracer.render(scene.cameras.at(0), 12, 12);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = tracer.render(scene.cameras.at(0), 12, 12);
    }
    EXPECT_EQ(one.radiance.rgb, two.radiance.rgb);
    EXPECT_EQ(one.standardError.rgb, two.standardError.rgb);
    EXPECT_EQ(one.radiance.emitterMask, two.radiance.emitterMask);
    size_t emitters = 0;
    for (uint8_t m : one.radiance.emitterMask) emitters += m;
    EXPECT_GT(emitters, 0u);  // the Cornell camera sees its light
}

TEST(Reference, CommandWritesImageErrorAndStats) {
    const auto dir = test::scratchDir("reference_cli");
    const auto r = test::runLuz("reference " + test::scenePath("cornell_box.gltf").string() + " -o " +
                                (dir / "ref.exr").string() + " --width 16 --samples 4 --quiet --stats " +
                                (dir / "ref.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const ImageRGB image = readExr(dir / "ref.exr");
    const ImageRGB error = readExr(dir / "ref.stderr.exr");
    EXPECT_EQ(image.width, 16u);
    EXPECT_EQ(error.width, 16u);
    EXPECT_TRUE(std::filesystem::exists(dir / "ref.png"));
    std::ifstream in(dir / "ref.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["samples_per_pixel"].get<int>(), 4);
    EXPECT_GT(j["mean_standard_error"].get<double>(), 0.0);
}

TEST(Reference, BadInputLikeRender) {
    const auto dir = test::scratchDir("reference_bad");
    EXPECT_EQ(test::runLuz("reference --samples 0").exitCode, 2);
    EXPECT_EQ(test::runLuz("reference --samples x").exitCode, 2);
    const auto r = test::runLuz("reference " + (dir / "nope.gltf").string() + " -o " + (dir / "x.exr").string());
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("nope.gltf"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
    EXPECT_FALSE(std::filesystem::exists(dir / "x.stderr.exr"));
    const auto unwritable = test::runLuz("reference -o " + (dir / "missing_dir" / "x.exr").string());
    EXPECT_EQ(unwritable.exitCode, 1) << unwritable.output;
}

// An image the host cannot hold is refused before the tracing, as luz render refuses one
// (render/output/image_fit.h), naming the largest size that fits: here a limited address space (a machine,
// container or `ulimit -v` with little free: 256 MiB beyond what the worker threads reserve,
// core/host_memory.h) against the ~8 GiB of a 16384^2 reference. The size it names really fits
// at the same limit: that run goes to the end (it ran out of memory in the PNG encoder, and
// stb's assert aborted luz, before the thread allowance and the encoder's error).
TEST(Reference, AnImageTheHostCannotHoldIsRefusedBeforeWork) {
#if LUZ_SANITIZED
    GTEST_SKIP() << "AddressSanitizer cannot run in a limited address space (its shadow is a reservation of terabytes)";
#endif
    const auto dir = test::scratchDir("reference_too_large");
    const uint64_t threads = std::max(1u, std::thread::hardware_concurrency());
    const uint64_t limit = (uint64_t(256) << 20) + threads * (uint64_t(72) << 20);
    const std::string scene = test::scenePath("cornell_box.gltf").string() + " --samples 1";
    const auto r = test::runLuzWithAddressSpace("reference " + scene + " --width 16384 --height 16384 -o " +
                                                    (dir / "big.exr").string(), limit);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--width 16384 --height 16384: it needs about 8.2 GiB of host memory"), std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("path tracing"), std::string::npos) << "traced before the check:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "big.exr"));
    EXPECT_FALSE(std::filesystem::exists(dir / "big.png"));
    EXPECT_FALSE(std::filesystem::exists(dir / "big.stderr.exr"));
    const size_t at = r.output.find("the largest image of this aspect that fits is ");
    ASSERT_NE(at, std::string::npos) << r.output;
    unsigned w = 0, h = 0;
    ASSERT_EQ(std::sscanf(r.output.c_str() + at + 46, "%u x %u", &w, &h), 2) << r.output;
    EXPECT_EQ(w, h);
    // Under the 256 MiB less what the process maps at the start: 33 bytes a pixel (2605^2 on 2 cores).
    EXPECT_GT(w, 1000u);
    EXPECT_LE(uint64_t(w) * h * 33, uint64_t(256) << 20);
    const auto fits = test::runLuzWithAddressSpace("reference " + scene + " --width " + std::to_string(w) +
                                                       " --height " + std::to_string(h) + " -o " + (dir / "fits.exr").string(),
                                                   limit);
    EXPECT_EQ(fits.exitCode, 0) << fits.output;
    EXPECT_TRUE(std::filesystem::exists(dir / "fits.exr"));
}

}  // namespace
}  // namespace luz
