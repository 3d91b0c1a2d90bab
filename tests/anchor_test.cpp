// The absolute anchor (issue 20 item 5): `luz render` with its defaults against `luz reference`,
// the unbiased path tracer (app/pathtrace, itself tested against furnaces and closed forms in
// reference_test.cpp), both made here, on the Cornell box and on the point-lit room. The measures
// are the trade study's (app/metrics/image_error.h, docs/tradeoff.md): mean relative error per
// pixel and the ratio of the image means, over pixels that do not see an emitter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/scene_camera.h"
#include "metrics/image_error.h"
#include "pathtrace/path_tracer.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz {
namespace {

struct Anchor {
    ImageError error;         // the render against the reference
    ImageError lessIndirect;  // the render with 5 % of the reference's indirect light taken away
    ImageError overPi;        // the render divided by pi (radiance read as exitance, or the reverse)
    double indirectShare = 0.0;
    double meanNoise = 0.0;  // the reference mean's relative standard error
    glm::dvec3 channelRatio{0.0};  // the image's mean over the reference's, per channel (compared pixels)
};

// leaveOutEmitters false: every pixel is compared (a furnace, whose every wall emits).
Anchor renderAgainstReference(const std::string& sceneName, uint32_t size, uint32_t samples,
                              const std::filesystem::path& scenePath = {}, bool leaveOutEmitters = true) {
    const auto dir = test::scratchDir("Anchor_" + sceneName);
    const std::string scene = scenePath.empty() ? test::scenePath(sceneName + ".gltf").string() : scenePath.string();
    const std::string frame = " --width " + std::to_string(size) + " --height " + std::to_string(size);
    const auto reference = test::runLuz("reference " + scene + frame + " --samples " + std::to_string(samples) +
                                        " --quiet -o " + (dir / "reference.exr").string(), 600);
    EXPECT_EQ(reference.exitCode, 0) << reference.output;
    // The reference is a camera's pixels (the light over the pixel's area); the render samples them
    // at 16 subpixel points with 16 light samples each (--light-samples is per pixel), so each
    // point is the estimator the bounds below were set for (at the pixel centres, against a
    // centre-sampled reference) and a straight edge is resolved to 1/32 of its contrast
    // (antialias_test). At --spp 4, four light samples a point, the Cornell box scores
    // 8.1 % here: the edges of 64 x 64 pixels resolved to quarters, and a noisier direct light
    // (docs/antialiasing.md).
    const auto render = test::runLuz("render " + scene + frame + " --spp 16 --light-samples 256 --quiet -o " +
                                     (dir / "render.exr").string());
    EXPECT_EQ(render.exitCode, 0) << render.output;
    Anchor a;
    if (reference.exitCode != 0 || render.exitCode != 0) return a;
    ImageRGB ref = readExr(dir / "reference.exr");
    const ImageRGB refError = readExr(dir / "reference.stderr.exr");
    const ImageRGB image = readExr(dir / "render.exr");

    // The EXR keeps no emitter mask: the camera rays alone find it again (pathtrace/path_tracer.h's
    // emitterPixels, as the trade study does). The direct light alone: next-event estimation at the
    // first hit only (unbiased for
    // direct light: light sampling is the only strategy there), for the perturbed image.
    const Scene s = loadScene(scene);
    const Camera camera = chooseCamera(s, "");
    if (leaveOutEmitters) ref.emitterMask = emitterPixels(s, camera, size, size);
    PathTraceOptions directOnly;
    directOnly.samplesPerPixel = 64;
    directOnly.lightSampling = LightSampling::lightOnly;
    directOnly.maxHits = 1;
    const ImageRGB direct = PathTracer(s, directOnly).render(camera, size, size).radiance;

    a.error = compareImages(image, ref, &refError);
    auto leftOut = [&](size_t pixel) { return !ref.emitterMask.empty() && ref.emitterMask[pixel]; };
    ImageRGB lessIndirect = image, overPi = image;
    double all = 0.0, indirect = 0.0;
    glm::dvec3 imageSum(0.0), refSum(0.0);
    for (size_t i = 0; i < image.rgb.size(); ++i) {
        const float ind = ref.rgb[i] - direct.rgb[i];
        lessIndirect.rgb[i] -= 0.05f * ind;
        overPi.rgb[i] /= float(M_PI);
        if (leftOut(i / 3)) continue;
        all += ref.rgb[i], indirect += ind;
        imageSum[int(i % 3)] += image.rgb[i], refSum[int(i % 3)] += ref.rgb[i];
    }
    a.channelRatio = imageSum / refSum;
    std::printf("mean ratio per channel: R %.4f, G %.4f, B %.4f\n", a.channelRatio.r, a.channelRatio.g, a.channelRatio.b);
    a.lessIndirect = compareImages(lessIndirect, ref, &refError);
    a.overPi = compareImages(overPi, ref, &refError);
    a.indirectShare = indirect / all;
    // The standard error of the reference's mean (pixels independent), relative to it.
    double var = 0.0;
    for (size_t i = 0; i < refError.rgb.size(); ++i)
        if (!leftOut(i / 3)) var += double(refError.rgb[i]) * refError.rgb[i];
    a.meanNoise = std::sqrt(var) / all;
    std::printf("reference mean's relative standard error %.4f\n", a.meanNoise);
    std::printf("%s %ux%u, reference %u spp: MRE %.4f (reference noise MRE %.4f), mean ratio %.4f, relative RMSE "
                "%.4f (noise-corrected %.4f); %zu pixels, %zu see an emitter; indirect share %.3f; with 5 %% less "
                "indirect: MRE %.4f, mean ratio %.4f; over pi: MRE %.4f, mean ratio %.4f\n",
                sceneName.c_str(), size, size, samples, a.error.meanRelativeError, a.error.referenceNoiseMre,
                a.error.meanRatio, a.error.relativeRmse, a.error.relativeNoiseCorrectedRmse, a.error.pixels,
                a.error.emitterPixels, a.indirectShare, a.lessIndirect.meanRelativeError, a.lessIndirect.meanRatio,
                a.overPi.meanRelativeError, a.overPi.meanRatio);
    return a;
}

// Both: 64 x 64 (the camera's pixel centres in both passes), `luz render` with every default
// (2 000 patches, hemicube 128, progressive to 1e-3, --direct pixel with 16 light samples,
// --device gpu).
//
// Cornell box, reference 1 024 paths per pixel (deterministic: per-pixel PCG32 streams). Its noise
// as an MRE (what a perfect image would score) is measured by the test: 4.6 %.
// - MRE, with --direct pixel (issue 18, the default): measured 5.6 % (and 5.61 % with 16 subpixel
//   points against the area-sampled reference, whose noise MRE is then 4.84 %), 1.0 % above the reference's
//   noise MRE (a noisy reference adds at most its own noise MRE: |x - r - n| <= |x - r| + |n|);
//   bound 1.5 % + noise + 0.5 % for the solver changes under way = 6.6 %. The --direct patch
//   image (the Gouraud B) measures 6.7 % here and fails it (it passed the 10.7 % this bound was
//   before). At 256 x 256 against 4 096 spp: docs/direct_pixel.md.
// - Mean ratio: measured 0.9991 (--direct patch 0.9975); the reference mean's own standard error
//   is 0.06 % here; the solver changes move it by up to 0.5 %: bound |ratio - 1| < 0.6 %. Indirect
//   light is 48 % of this image, so 5 % less of it is a 2.4 % darker image (0.9775: fails), and
//   the image read as exitance instead of radiance (a factor pi) is 0.32 (fails); both are checked.
TEST(Anchor, CornellBoxWithTheDefaultsAgainstThePathTracer) {
    const Anchor a = renderAgainstReference("cornell_box", 64, 1024);
    ASSERT_GT(a.error.pixels, 4000u);
    EXPECT_GT(a.error.emitterPixels, 0u);  // the light is in view and left out
    EXPECT_LT(a.error.meanRelativeError, 0.015 + a.error.referenceNoiseMre + 0.005);
    EXPECT_NEAR(a.error.meanRatio, 1.0, 0.006);
    // The bounds catch what they are for.
    EXPECT_GT(std::abs(a.lessIndirect.meanRatio - 1.0), 0.006) << "5 % less indirect light would pass";
    EXPECT_GT(std::abs(a.overPi.meanRatio - 1.0), 0.5);
}

// The point-lit room (scenes/point_lights.gltf: no emitter in view, a point and a spot light, a
// chrome sphere and a mirror), reference 1 024 paths per pixel. Its noise is heavy-tailed (the
// point light under the ceiling: irradiance I cos / d^2 at the ceiling near it): the mean ratio
// measured 0.926, 0.906 and 0.921 against 256, 1 024 and 4 096 spp, more spread than the 0.24-0.5 %
// standard error the samples give.
// Why the render is ~8 % darker here (issue 20): not the lights. tests/lights_render_test.cpp's
// FloorUnderLight checks them against the closed form rho I cos / (pi d^2): the reference within
// 3e-6 per pixel, the render 0.990 at the foot (its patch mean) and 0.994-1.002 in the image mean,
// on both devices. The radiosity solve gives the metals no diffuse rho and carries no light through
// them (CONVENTIONS.md: until the extended form factors land, the solve sees only rho), so what the
// mirror (k_r 0.95) and the chrome sphere (0.9) send on to the walls is absorbed, while the path
// tracer carries it. Measured at 64 x 64, 1 024 spp (mean ratio 0.905): the diffuse pixels (the
// metals' 533 pixels left out) are 0.874 of the reference, the metal pixels themselves (the Whitted
// pass) 0.995; the reference's diffuse pixels are 12.7 % brighter than with the metals black (base
// colour 0: no rho, no k_r in either pass; 9.3 % at 256 spp), the render's not at all (ratio
// 1.0000). With the metals black the render is 0.985 of the reference: the next test.
// The extended form factors (issue 19) since carry the walls' light through both metals: 0.9466 at
// 2fff2f2 (this reference). The punctual lights' mirror images in the first shot (issue 19 item 5,
// raytrace/light/specular/mirror_lights.h) add the bulb's and the spot's light through the back wall's
// planar mirror (18 x 17 cm, a small share): 0.9512. The light rays through the chrome sphere, a
// curved mirror (raytrace/light/specular/caustic_light.h), add what it reflects of the punctual lights onto
// the walls: 0.9832; what is left is about the black-metal room's discretisation below (0.9925).
// Bounds: 0.97-1.0 (the reference's spread above and the solver changes' 0.5 %); the room without
// the light rays (0.9512), with 5 % less indirect light (0.968) or over pi (0.31) fails them.
// MRE with --direct pixel: measured 10.4 % (noise MRE 6.82 %; 8.72 % before the light rays, 8.95 %
// before the extended form factors): a heavy-tailed reference's MRE favours a darker image (its
// typical pixel lies below its mean), so the brighter, right image scores worse against this one,
// and better against a quiet one (131 072 paths a pixel: 7.62 -> 6.66 %, docs/tradeoff.md); bound
// 3.5 % + noise + 0.5 %.
TEST(Anchor, PointLitRoomWithTheDefaultsAgainstThePathTracer) {
    const Anchor a = renderAgainstReference("point_lights", 64, 1024);
    ASSERT_GT(a.error.pixels, 4000u);
    EXPECT_LT(a.error.meanRelativeError, 0.035 + a.error.referenceNoiseMre + 0.005);
    EXPECT_GT(a.error.meanRatio, 0.97);
    EXPECT_LT(a.error.meanRatio, 1.0);
    EXPECT_LT(a.lessIndirect.meanRatio, 0.97) << "5 % less indirect light would pass";
    EXPECT_LT(a.overPi.meanRatio, 0.87);
}

// The same room with the chrome and the mirror black (base colour 0: rho = 0 and k_r = 0 in both
// passes), so both passes model the same light paths: what remains is the radiosity's own
// discretisation of the point light's hot spots (the ceiling 13 cm above the bulb, the spot's cone
// edge on the tall block), patch means Gouraud-shaded, which shrinks with the patches (8 000
// patches: see docs/tradeoff.md). Reference 1 024 spp, noise MRE 5.3 %, indirect share 38 %.
// With --direct pixel (issue 18) each pixel's own shadow rays take the hot spots exactly; what the
// patches still carry is the indirect light.
// - Mean ratio: measured 0.9925 (--direct patch 0.9848); bound 0.9925 less 0.8 % (the solver
//   changes' 0.5 %, the reference's noise), 1.008 above. 5 % less indirect light (0.974) fails it,
//   and so does a factor pi (0.31); both are checked.
// - MRE: measured 6.2 %, of which the reference's noise is 5.3 %, both at the pixel centres; against
//   the area-sampled reference (16 subpixel points) 7.27 %, noise 5.74 %. The extra point is the
//   black metals' silhouettes against the lit walls: an edge pixel the wall covers by a fraction c
//   reads c L_wall, so its relative error is the coverage error over c, large where c is small,
//   however many points sample it (16 points resolve c to about 1/32), while at the centres both
//   images saw the same first hit. Bound 2 % + noise + 0.5 % (the patch image, 9.3 % against the
//   centre-sampled reference, is no longer checked against it; the bound was 4 % + noise + 1.5 %).
TEST(Anchor, PointLitRoomWithBlackMetalsAgainstThePathTracer) {
    std::ifstream in(test::scenePath("point_lights.gltf"));
    nlohmann::json doc = nlohmann::json::parse(in);
    int blackened = 0;
    for (auto& m : doc["materials"])
        if (m["name"] == "chrome" || m["name"] == "mirror") {
            m["pbrMetallicRoughness"]["baseColorFactor"] = {0.0, 0.0, 0.0, 1.0};
            ++blackened;
        }
    ASSERT_EQ(blackened, 2);
    const auto path = test::scratchDir("Anchor_black_metals_scene") / "point_lights_black_metals.gltf";
    std::ofstream(path) << doc.dump();
    const Anchor a = renderAgainstReference("point_lights_black_metals", 64, 1024, path);
    ASSERT_GT(a.error.pixels, 3500u);  // the metals' pixels are black in both, and compared
    EXPECT_LT(a.error.meanRelativeError, 0.02 + a.error.referenceNoiseMre + 0.005);
    EXPECT_GT(a.error.meanRatio, 0.9925 - 0.008);
    EXPECT_LT(a.error.meanRatio, 1.008);
    EXPECT_LT(a.lessIndirect.meanRatio, 0.9925 - 0.008) << "5 % less indirect light would pass";
    EXPECT_LT(a.overPi.meanRatio, 0.87);
}

// The furnace with a half-reflecting mirror (issue 19 item 2): the closed unit cube, five
// walls emitting E = 1 and reflecting rho = 0.5, the sixth (z = 0) a mirror of k_r 0.5 (base colour
// 0.5, metallic 1, roughness 0), seen from inside; every pixel compared (all but the mirror's see
// an emitter: the total, emission included). The mirror absorbs half of what meets it, so no closed
// form: `luz render` with its defaults (the extended form factors, progressive to 1e-3, the ray
// pass in the mirror) against `luz reference`, 48 x 48, 256 paths per pixel (every path gathers
// emission at each hit: the mean's standard error is 0.07 %). Bound: the 1 % on the mean
// ratio; measured 1.0020 (MRE 5.9 %, the reference's noise MRE 4.9 %). With the mirror black in
// the solve (the extended factors off, the ray pass unchanged: a local build) it read 0.8883, and
// 5 % less indirect light (60 % of this image) reads 0.972: both fail, the second is checked.
TEST(Anchor, HalfMirrorFurnaceTotalAgainstThePathTracer) {
    std::vector<test::GltfMesh> faces;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            test::GltfMesh f;
            const glm::vec3 centre(0.5f);
            for (auto [u, v] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
                glm::vec3 p(0.0f);
                p[axis] = float(side);
                p[(axis + 1) % 3] = float(u);
                p[(axis + 2) % 3] = float(v);
                f.positions.push_back(p);
            }
            // Counter-clockwise seen from inside (front faces into the cube).
            const glm::vec3 n = glm::cross(f.positions[1] - f.positions[0], f.positions[2] - f.positions[0]);
            f.indices = glm::dot(n, centre - f.positions[0]) > 0.0f ? std::vector<uint32_t>{0, 1, 2, 0, 2, 3}
                                                                     : std::vector<uint32_t>{0, 2, 1, 0, 3, 2};
            const bool mirror = axis == 2 && side == 0;
            f.baseColor = glm::vec3(0.5f);
            f.metallic = mirror ? 1.0f : 0.0f;
            f.roughness = mirror ? 0.0f : 1.0f;
            f.emissive = mirror ? glm::vec3(0.0f) : glm::vec3(float(1.0 / M_PI));  // E = pi L_e = 1
            faces.push_back(f);
        }
    const auto path = test::scratchDir("Anchor_half_mirror_furnace_scene") / "half_mirror_furnace.gltf";
    test::writeFile(path, test::gltfScene(faces, test::GltfCamera{{0.5f, 0.5f, 0.9f}, {0.5f, 0.5f, 0.0f}, 1.2f}));
    const Anchor a = renderAgainstReference("half_mirror_furnace", 48, 256, path, false);
    ASSERT_EQ(a.error.pixels, 48u * 48u);
    EXPECT_NEAR(a.error.meanRatio, 1.0, 0.01);
    EXPECT_GT(std::abs(a.lessIndirect.meanRatio - 1.0), 0.01) << "5 % less indirect light would pass";
}

// A room lit only by a point light that the floor sees only in the mirror ceiling (issue 19 item 5,
// scenes/mirror_point_light.gltf): the light's image in the mirror is part of the radiosity's first
// shot (raytrace/light/specular/mirror_lights.h), and --direct pixel keeps it in the patches' indirect part.
// The path tracer finds that light at the mirror hit after a diffuse bounce, by next-event
// estimation of the mirror's highlight lobe (shared/punctual.h: a normalised lobe about the mirror
// direction whose albedo tends to k_r), so it carries the same energy, blurred by the lobe's ~1
// degree. Reference 8 192 paths per pixel (the light through the mirror is found only when a
// diffuse bounce lands in that narrow lobe: a heavy-tailed estimate, noise MRE ~19 % per pixel).
// - Mean ratio: measured 1.0086 (--direct patch 1.0149); before the images (the mirror absorbing
//   the point light in the solve, main at 2fff2f2) 0.6201. Bound 3 % (the "within a few %").
TEST(Anchor, PointLightSeenOnlyInAMirrorAgainstThePathTracer) {
    const Anchor a = renderAgainstReference("mirror_point_light", 48, 8192);
    ASSERT_EQ(a.error.pixels, 48u * 48u);
    EXPECT_NEAR(a.error.meanRatio, 1.0, 0.03);
    EXPECT_LT(a.meanNoise, 0.01);  // the reference's mean is good to well under the bound
}

// A shipped scene with its material "mirror" changed by `edit` (its pbrMetallicRoughness), written
// as NAME.gltf in a scratch directory; empty where the scene has no such material.
std::filesystem::path withMirror(const std::string& scene, const std::string& name,
                                 const std::function<void(nlohmann::json&)>& edit) {
    std::ifstream in(test::scenePath(scene + ".gltf"));
    nlohmann::json gltf = nlohmann::json::parse(in);
    bool found = false;
    for (auto& m : gltf["materials"])
        if (m["name"] == "mirror") edit(m["pbrMetallicRoughness"]), found = true;
    if (!found) return {};
    const auto path = test::scratchDir("Anchor_" + name + "_scene") / (name + ".gltf");
    test::writeFile(path, gltf.dump());
    return path;
}

// The mirror Cornell box (scenes/mirror_cornell.gltf) with its back wall half mirror, half diffuse
// (metallic 0.5, base colour 0.95: k_r 0.475, rho 0.475): a surface that keeps its cells and passes
// light on (docs/extended_form_factors.md, "Surfaces both mirror and diffuse"). Reference 1 024
// paths per pixel. Measured: mean ratio R 0.982, G 0.991, B 0.995; with each of its cells counted
// twice (as before 2026-12-25) 1.322, 1.405, 1.415. Bound 3 % a channel, the goal for the
// mirror scenes.
TEST(Anchor, HalfMirrorCornellBoxAgainstThePathTracer) {
    const auto path = withMirror("mirror_cornell", "half_mirror_cornell",
                                 [](nlohmann::json& pbr) { pbr["metallicFactor"] = 0.5; });
    ASSERT_FALSE(path.empty());
    const Anchor a = renderAgainstReference("half_mirror_cornell", 48, 1024, path);
    ASSERT_GT(a.error.pixels, 1000u);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.channelRatio[c], 1.0, 0.03) << "channel " << c;
}

// The room lit only through its mirror ceiling (scenes/mirror_lit_room.gltf) with a gold-like
// mirror, k_r (0.95, 0.64, 0.27): the floor's light has come through the mirror, so each channel
// is dimmed by its own k_r (tinted_specular_test.cpp checks the solve against grey mirrors).
// Reference 1 024 paths per pixel (its mean's relative standard error 0.7 %). Measured mean ratio
// R 0.9930, G 0.9974, B 0.9951; with one luminance-weighted factor for the three channels (as
// before 2026-12-25) R 0.7536, G 1.0419, B 1.7978. Bound 3 % a channel, the goal for the
// mirror scenes.
TEST(Anchor, GoldMirrorLitRoomPerChannelAgainstThePathTracer) {
    const auto path = withMirror("mirror_lit_room", "gold_mirror_lit_room", [](nlohmann::json& pbr) {
        pbr["baseColorFactor"] = {0.95, 0.64, 0.27, 1.0};
    });
    ASSERT_FALSE(path.empty());
    const Anchor a = renderAgainstReference("gold_mirror_lit_room", 48, 1024, path);
    ASSERT_GT(a.error.pixels, 1000u);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.channelRatio[c], 1.0, 0.03) << "channel " << c;
}

}  // namespace
}  // namespace luz
