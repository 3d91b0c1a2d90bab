// The offscreen Gouraud pass on the Vulkan device (lavapipe in CI) with validation on: zero
// validation errors, pixels that see the Cornell light read its L_e, furnace images read
// L_e / (1 - rho), EXR round trip, tone mapping.
#include <gtest/gtest.h>

#include <cmath>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "render/camera_math.h"
#include "render/output/exr_io.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

vk::ContextOptions validated() {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = true;  // always in tests; a missing layer throws instead of being skipped
    return o;
}

ImageRGB renderScene(vk::Context& context, const std::string& name, uint32_t size, uint32_t patches, bool solve,
                     Solver solver = Solver::jacobi) {
    const Scene scene = loadScene(test::scenePath(name));
    MeshingOptions m;
    m.maxPatches = patches;
    const PatchMesh mesh = meshScene(scene, m);
    std::vector<glm::dvec3> B;
    if (solve) {
        RadiositySettings s;
        s.solver = solver;
        s.hemicube = 64;
        s.solve.tolerance = 1e-7;
        s.solve.maxIterations = 100000;
        B = solveRadiosityCpu(scene, mesh, s).result.radiosity;
    } else {
        B = RadiosityProblem::fromScene(scene, mesh).emission;  // emission only: B = E
    }
    GouraudRaster raster(context, size, size);
    return raster.render(makeRasterMesh(scene, mesh, vertexRadiosity(mesh, B)), scene.cameras.at(0), scene.bounds.diagonal());
}

TEST(Render, CornellLightPixelsReadTheirRadiance) {
    vk::Context context(validated());
    ASSERT_TRUE(context.validationEnabled());
    for (bool solve : {false, true}) {
        const ImageRGB image = renderScene(context, "cornell_box.gltf", 128, 500, solve);
        size_t lightPixels = 0;
        for (uint32_t y = 0; y < image.height; ++y)
            for (uint32_t x = 0; x < image.width; ++x) {
                if (!image.emitterMask[size_t(y) * image.width + x]) continue;
                ++lightPixels;
                // The light is black (rho 0), so with or without bounced light it shows L_e
                // exactly; 1e-3 leaves room for float rounding of pi * L_e / pi.
                const glm::vec3 c = image.at(x, y);
                ASSERT_NEAR(c.r, 17.0f, 1e-3f);
                ASSERT_NEAR(c.g, 12.0f, 1e-3f);
                ASSERT_NEAR(c.b, 4.0f, 1e-3f);
            }
        // 130 x 105 mm seen from 0.8 m with a 39.3 degree field: about 0.5 % of the image.
        EXPECT_GT(lightPixels, 40u);
        EXPECT_LT(lightPixels, 300u);
        // Everything else: black before radiosity, lit after.
        const glm::vec3 wall = image.at(image.width / 2, image.height / 2);
        if (solve) EXPECT_GT(wall.r, 0.05f);
        else EXPECT_EQ(wall.r, 0.0f);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(Render, FurnaceImageReadsLeOverOneMinusRho) {
    vk::Context context(validated());
    for (auto [name, rho] : {std::pair{"furnace_50.gltf", 0.5}, std::pair{"furnace_90.gltf", 0.9}}) {
        const ImageRGB image = renderScene(context, name, 64, 150, true);
        const double expected = 1.0 / (1.0 - rho);
        for (size_t i = 0; i < image.rgb.size(); ++i) ASSERT_NEAR(image.rgb[i], expected, 0.005 * expected) << name;
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(Render, ValidationLayerReallyReports) {
    // Proves the layer is loaded and its errors reach the counter: an anisotropic sampler without
    // the samplerAnisotropy feature enabled is a validation error the driver tolerates.
    vk::Context context(validated());
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.anisotropyEnable = VK_TRUE;
    info.maxAnisotropy = 4.0f;
    VkSampler sampler = VK_NULL_HANDLE;
    vkCreateSampler(context.device(), &info, nullptr, &sampler);
    if (sampler) vkDestroySampler(context.device(), sampler, nullptr);
    EXPECT_GE(context.validationErrors(), 1u);
}

TEST(Render, ExrRoundTripIsExact) {
    ImageRGB image(7, 5);
    for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = float(i) * 0.37f - 3.0f + (i == 4 ? 1e30f : 0.0f);
    const auto dir = test::scratchDir("exr_round_trip");
    writeExr(dir / "a.exr", image);
    const ImageRGB back = readExr(dir / "a.exr");
    ASSERT_EQ(back.width, 7u);
    ASSERT_EQ(back.height, 5u);
    EXPECT_EQ(back.rgb, image.rgb);  // float32 channels, lossless compression: bit-exact
    // No temporary file is left behind.
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 1u);
}

TEST(Render, ToneMapIsSrgbAndExposureIgnoresEmitters) {
    EXPECT_NEAR(srgbEncode(0.0f), 0.0f, 1e-7f);
    EXPECT_NEAR(srgbEncode(1.0f), 1.0f, 1e-6f);
    EXPECT_NEAR(srgbEncode(0.5f), 0.735357f, 1e-5f);      // sRGB transfer function
    EXPECT_NEAR(srgbEncode(0.002f), 0.02584f, 1e-5f);     // linear toe
    ImageRGB image(4, 1);
    image.emitterMask = {0, 0, 0, 1};
    for (uint32_t x = 0; x < 4; ++x) image.set(x, 0, glm::vec3(x == 3 ? 100.0f : 0.5f));
    EXPECT_NEAR(autoExposure(image), 2.0f, 1e-6f);  // the wall at 0.5 maps to 1, the emitter clips
}

}  // namespace
}  // namespace luz
