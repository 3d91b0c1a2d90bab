// The error measures themselves (metrics/): image errors on images whose answer is known by
// construction, per-patch errors, and Howell's closed forms against their published values.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "metrics/form_factor_error.h"
#include "metrics/image_error.h"
#include "metrics/patch_error.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "support/patch_builder.h"

namespace luz {
namespace {

ImageRGB constantImage(uint32_t w, uint32_t h, glm::vec3 v) {
    ImageRGB image(w, h);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) image.set(x, y, v);
    return image;
}

TEST(Metrics, IdenticalImagesHaveNoError) {
    const ImageRGB a = constantImage(8, 4, {0.2f, 0.5f, 1.0f});
    const ImageError e = compareImages(a, a);
    EXPECT_EQ(e.pixels, 32u);
    EXPECT_EQ(e.meanRelativeError, 0.0);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_EQ(e.referenceNoiseRmse, -1.0);  // no standard errors given
}

TEST(Metrics, ScaledImageGivesItsScale) {
    const ImageRGB ref = constantImage(8, 8, {1.0f, 1.0f, 1.0f});
    const ImageRGB img = constantImage(8, 8, {1.1f, 1.1f, 1.1f});
    const ImageError e = compareImages(img, ref, nullptr, 0.01);
    // sum_c |x - r| = 0.3, sum_c r = 3, floor = 0.01 x 3.
    EXPECT_NEAR(e.meanRelativeError, 0.3 / 3.03, 1e-6);
    EXPECT_NEAR(e.rmse, 0.1, 1e-6);
    EXPECT_NEAR(e.relativeRmse, 0.1, 1e-6);
    EXPECT_NEAR(e.referenceMean, 1.0, 1e-7);
    EXPECT_NEAR(e.meanRatio, 1.1, 1e-6);
}

TEST(Metrics, EmitterPixelsAreLeftOut) {
    ImageRGB ref = constantImage(4, 4, {1.0f, 1.0f, 1.0f});
    ImageRGB img = ref;
    img.emitterMask.assign(16, 0);
    ref.emitterMask.assign(16, 0);
    img.set(1, 1, {1000.0f, 0.0f, 0.0f});  // a light seen by the image
    img.emitterMask[5] = 1;
    ref.set(2, 3, {50.0f, 50.0f, 50.0f});  // a light seen by the reference
    ref.emitterMask[14] = 1;
    const ImageError e = compareImages(img, ref);
    EXPECT_EQ(e.pixels, 14u);
    EXPECT_EQ(e.emitterPixels, 2u);
    EXPECT_EQ(e.rmse, 0.0);
}

// A perfect image against a noisy reference: the noise-corrected RMSE must see (almost) no error
// and the plain RMSE must equal the noise. With 3 x 64 x 64 Gaussian samples of sigma 0.05, the
// estimated variance is within ~3 % of sigma^2 (its relative spread is sqrt(2 / 12288) = 1.3 %).
TEST(Metrics, NoiseCorrectionRemovesReferenceNoise) {
    const uint32_t n = 64;
    const float sigma = 0.05f;
    const ImageRGB truth = constantImage(n, n, {1.0f, 0.5f, 0.25f});
    ImageRGB noisy = truth;
    std::mt19937 rng(12345);
    std::normal_distribution<float> gauss(0.0f, sigma);
    for (float& v : noisy.rgb) v += gauss(rng);
    const ImageRGB se = constantImage(n, n, glm::vec3(sigma));
    const ImageError e = compareImages(truth, noisy, &se);
    EXPECT_NEAR(e.rmse, sigma, 0.03 * sigma);
    EXPECT_NEAR(e.referenceNoiseRmse, sigma, 1e-7);
    EXPECT_LT(e.noiseCorrectedRmse, 0.25 * sigma);  // sqrt(0.06) sigma at 3 % of the variance
    EXPECT_NEAR(e.meanRelativeError, e.referenceNoiseMre, 0.05 * e.referenceNoiseMre);
    // An image 10 % high against the same reference: the correction recovers the true error.
    ImageRGB high = truth;
    for (float& v : high.rgb) v *= 1.1f;
    const ImageError h = compareImages(high, noisy, &se);
    const double trueRmse = 0.1 * std::sqrt((1.0 + 0.25 + 0.0625) / 3.0);
    EXPECT_NEAR(h.noiseCorrectedRmse, trueRmse, 0.05 * trueRmse);
}

TEST(Metrics, ImageMismatchAndNonFiniteAreErrors) {
    const ImageRGB a = constantImage(4, 4, glm::vec3(1.0f));
    EXPECT_THROW(compareImages(a, constantImage(4, 5, glm::vec3(1.0f))), Error);
    ImageRGB bad = a;
    bad.rgb[7] = std::nanf("");
    EXPECT_THROW(compareImages(bad, a), Error);
}

TEST(Metrics, PatchErrorRelativeToMaxB) {
    test::MeshBuilder b;
    b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 2);  // 4 patches of 0.25 m^2
    std::vector<glm::dvec3> ref = {glm::dvec3(10.0), glm::dvec3(1.0), glm::dvec3(1.0), glm::dvec3(1.0)};
    std::vector<glm::dvec3> sol = ref;
    sol[2] = glm::dvec3(1.5);
    const PatchError e = comparePatchRadiosity(sol, ref, b.mesh);
    EXPECT_DOUBLE_EQ(e.maxReference, 10.0);
    EXPECT_DOUBLE_EQ(e.maxAbsoluteError, 0.05);
    EXPECT_EQ(e.worstPatch, 2u);
    EXPECT_NEAR(e.rmsError, std::sqrt(0.25 / 4.0) / 10.0, 1e-12);  // one of four equal areas off by 0.5
    EXPECT_NEAR(e.meanRelativeError, 0.5 / 4.0, 1e-12);
    EXPECT_THROW(comparePatchRadiosity(std::vector<glm::dvec3>(3), ref, b.mesh), Error);
}

// Howell's catalogue values (also in tests/hemicube_test.cpp), reciprocity between the two
// rectangles of C-14, and the B-13 limit of C-41 for a tiny first disc.
TEST(Metrics, HowellClosedForms) {
    EXPECT_NEAR(howellParallelRectangles(1, 1, 1), 0.1998249, 1e-6);
    EXPECT_NEAR(howellPerpendicularRectangles(1, 1, 1), 0.2000438, 1e-6);
    EXPECT_NEAR(howellCoaxialDiscs(1, 1, 1), (3.0 - std::sqrt(5.0)) / 2.0, 1e-12);
    EXPECT_NEAR(howellPointToCoaxialDisc(1, 1), 0.5, 1e-15);
    // A1 F12 = A2 F21: rectangle 1 is w x l, rectangle 2 is h x l.
    const double w = 0.7, h = 1.9, l = 1.3;
    EXPECT_NEAR(w * howellPerpendicularRectangles(w, h, l), h * howellPerpendicularRectangles(h, w, l), 1e-12);
    EXPECT_NEAR(howellCoaxialDiscs(1e-4, 0.6, 0.8), howellPointToCoaxialDisc(0.6, 0.8), 1e-7);
    // Far apart, parallel squares tend to A / (pi d^2).
    EXPECT_NEAR(howellParallelRectangles(0.01, 0.01, 1.0), 1e-4 / 3.14159265358979, 1e-8);
}

// The hemicube's surface factor for C-11 and its error: small at N = 256 and falling with N.
TEST(Metrics, HemicubeFormFactorErrorFallsWithResolution) {
    test::MeshBuilder b;
    b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 8);    // sender, +z
    b.grid(glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), 4);  // receiver, -z
    const double exact = howellParallelRectangles(1, 1, 1);
    const double low = relativeFormFactorError(hemicubeSurfaceFormFactor(HemicubeCpu(b.mesh, {8}), b.mesh, 0, 64, 64, 80), exact);
    const double high =
        relativeFormFactorError(hemicubeSurfaceFormFactor(HemicubeCpu(b.mesh, {128}), b.mesh, 0, 64, 64, 80), exact);
    EXPECT_LT(high, low);
    EXPECT_LT(high, 0.005);  // the 8 x 8 midpoint rule over the sender is ~0.2 % off by itself
    EXPECT_THROW(hemicubeSurfaceFormFactor(HemicubeCpu(b.mesh, {8}), b.mesh, 0, 0, 64, 80), Error);
}

}  // namespace
}  // namespace luz
