// `luz reference` on the models luz render takes (issue 16 item 6): the uniform sky of unlit scenes
// (a path that leaves the scene picks up L), --scene, and the free camera, through the command line
// as a user runs it. Physics, not pasted numbers: a lone one-sided plane under the sky reads rho L;
// an open box reads at most L and more than its single bounce; each scene of a two-scene file its
// own reflectance; a free pose the image of a glTF camera at the same place, and luz render's
// silhouette. Every statistical tolerance comes from the reference's own standard-error image.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "raytrace/whitted_cpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz {
namespace {

namespace fs = std::filesystem;

struct Reference {
    test::RunResult run;
    ImageRGB image, error;  // OUT.exr and OUT.stderr.exr
    nlohmann::json stats;
};

Reference reference(const fs::path& dir, const fs::path& scene, const std::string& args) {
    Reference r;
    r.run = test::runLuz("reference " + scene.string() + " -o " + (dir / "ref.exr").string() + " --stats " +
                         (dir / "ref.json").string() + " " + args);
    if (r.run.exitCode != 0) return r;
    r.image = readExr(dir / "ref.exr");
    r.error = readExr(dir / "ref.stderr.exr");
    std::ifstream in(dir / "ref.json");
    r.stats = nlohmann::json::parse(in);
    return r;
}

fs::path writeScene(const fs::path& dir, const std::vector<test::GltfMesh>& meshes, const test::GltfCamera& camera) {
    const fs::path path = dir / "scene.gltf";
    test::writeFile(path, test::gltfScene(meshes, camera));
    return path;
}

float red(const ImageRGB& image, size_t pixel) { return image.rgb[3 * pixel]; }

// The mean of channel R over some pixels and its standard error: pixels are independent, so
// their variances (the standard-error image squared) add.
struct MeanEstimate {
    double mean = 0.0, standardError = 0.0;
    size_t pixels = 0;
};
template <typename Value>
MeanEstimate meanOver(const Reference& r, const std::vector<size_t>& pixels, Value value) {
    MeanEstimate m;
    double variance = 0.0;
    for (size_t i : pixels) {
        m.mean += value(i);
        variance += double(red(r.error, i)) * red(r.error, i);
    }
    m.pixels = pixels.size();
    if (!pixels.empty()) m.mean /= double(pixels.size()), m.standardError = std::sqrt(variance) / double(pixels.size());
    return m;
}

std::vector<size_t> allPixels(const ImageRGB& image) {
    std::vector<size_t> out(size_t(image.width) * image.height);
    for (size_t i = 0; i < out.size(); ++i) out[i] = i;
    return out;
}

// A camera 1 m up and 1 m back looking at the origin: every pixel sees the 20 m plane.
const test::GltfCamera kPlaneCamera{{0.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, 0.5f};

// A lone one-sided plane facing up, under the default sky (L = 1): its only neighbour is the sky,
// so a path is absorbed at the plane (probability 1 - rho) or leaves with weight 1 and reads L:
// the radiance is rho L exactly (a base colour of 1 is clamped to 0.999, CONVENTIONS.md).
// Tolerance: 4 standard errors of the image mean, plus 1e-5 relative for float rounding. At rho
// 0.999 that is 4 x 8.7e-5: an unclamped 1.0 (or a sky off by 2 %) is 11 (230) of them away.
TEST(ReferenceModels, LonePlaneUnderTheSkyReadsRhoL) {
    for (const float color : {0.5f, 1.0f}) {
        const double rho = std::min(color, 0.999f);
        const fs::path dir = test::scratchDir("reference_plane_" + std::to_string(int(color * 10)));
        const fs::path scene =
            writeScene(dir, {test::quadY(-10, -10, 10, 10, 0, true, glm::vec3(color))}, kPlaneCamera);
        const Reference r = reference(dir, scene, "--width 32 --samples 128");
        ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
        EXPECT_NE(r.run.output.find("added a uniform sky of radiance 1"), std::string::npos) << r.run.output;
        EXPECT_EQ(r.stats["sky"].get<double>(), 1.0);
        EXPECT_EQ(r.run.output.find("clamped") != std::string::npos, color > 0.999f) << r.run.output;
        const MeanEstimate m = meanOver(r, allPixels(r.image), [&](size_t i) { return red(r.image, i); });
        std::printf("plane rho %.3f: mean %.6f +- %.6f, exact %.6f (%.2f standard errors off)\n", rho, m.mean,
                    m.standardError, rho, std::abs(m.mean - rho) / m.standardError);
        EXPECT_GT(m.standardError, 0.0);
        EXPECT_NEAR(m.mean, rho, 4.0 * m.standardError + 1e-5 * rho) << color;
        for (size_t i = 0; i < r.image.rgb.size(); ++i) {
            ASSERT_GE(r.image.rgb[i], 0.0f);
            ASSERT_LE(r.image.rgb[i], 1.0f) << "above the sky's L at " << i / 3;
        }
    }
}

// The option and the rule as luz render has them: --sky L scales the answer, --sky 0 turns the sky
// off (a black image, with render's warning). The plane under L = 2.5 reads rho L (4 standard
// errors, as above).
TEST(ReferenceModels, SkyOptionSetsTheRadianceAndZeroTurnsItOff) {
    const fs::path dir = test::scratchDir("reference_sky_option");
    const fs::path scene = writeScene(dir, {test::quadY(-10, -10, 10, 10, 0, true, glm::vec3(0.5f))}, kPlaneCamera);
    const Reference bright = reference(dir, scene, "--width 16 --samples 128 --sky 2.5");
    ASSERT_EQ(bright.run.exitCode, 0) << bright.run.output;
    const MeanEstimate m = meanOver(bright, allPixels(bright.image), [&](size_t i) { return red(bright.image, i); });
    EXPECT_NEAR(m.mean, 0.5 * 2.5, 4.0 * m.standardError + 1e-5);
    const Reference off = reference(dir, scene, "--width 16 --samples 4 --sky 0");
    ASSERT_EQ(off.run.exitCode, 0) << off.run.output;
    EXPECT_NE(off.run.output.find("--sky 0: the image will be black"), std::string::npos) << off.run.output;
    for (float v : off.image.rgb) ASSERT_EQ(v, 0.0f);
}

// A unit box open at the top (five inward-facing one-sided faces, no lid) under the default sky,
// seen from above so that the frame holds the inside and sky around it.
const glm::vec3 kBoxLo{-0.5f, 0.0f, -0.5f}, kBoxHi{0.5f, 1.0f, 0.5f};
const test::GltfCamera kBoxCamera{{0.0f, 2.6f, 1.3f}, {0.0f, 0.2f, 0.0f}, 0.8f};

test::GltfMesh openBox(float rho) {
    test::GltfMesh m = test::box(kBoxLo, kBoxHi, true, glm::vec3(rho));
    m.indices.erase(m.indices.begin() + 18, m.indices.begin() + 24);  // box()'s face 3 is the top, y = hi
    return m;
}

// Where a camera ray meets the open box: the sky (it misses the box), the inside (it enters through
// the opening; the point and inward normal of the face it lands on), or neither (rim, outer walls).
struct BoxHit {
    enum { sky, inside, other } kind = other;
    glm::dvec3 point{0.0}, normal{0.0};
};
BoxHit traceOpenBox(const Ray& ray) {
    const glm::dvec3 o(ray.origin), d(ray.dir), lo(kBoxLo), hi(kBoxHi);
    double tNear = 0.0, tFar = 1e30;
    for (int a = 0; a < 3; ++a) {
        const double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
        tNear = std::max(tNear, std::min(t0, t1)), tFar = std::min(tFar, std::max(t0, t1));
    }
    BoxHit hit;
    if (tNear > tFar) return hit.kind = BoxHit::sky, hit;
    const double tTop = (hi.y - o.y) / d.y;
    const glm::dvec3 top = o + tTop * d;
    const double margin = 0.01;  // keep off the rim
    if (!(d.y < 0.0 && std::abs(top.x) < 0.5 - margin && std::abs(top.z) < 0.5 - margin)) return hit;
    hit.kind = BoxHit::inside;
    int axis = 1;
    double t = (lo.y - o.y) / d.y;
    for (int a : {0, 2}) {
        const double ta = ((d[a] > 0.0 ? hi[a] : lo[a]) - o[a]) / d[a];
        if (ta < t) t = ta, axis = a;
    }
    hit.point = o + t * d;
    hit.normal[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
    return hit;
}

// Under a uniform sky of radiance L with no other light no surface exceeds L (CONVENTIONS.md), and
// with walls to reflect from, a point inside reads more than its single bounce rho L F_sky, F_sky
// the point's form factor to the opening (Lambert's closed form: the opening is all the sky it
// sees). Tolerances: the bound holds per sample (a grey path's weight stays 1: each sample is 0 or
// L), so per pixel up to float rounding (1e-6); pixels that see no surface read L exactly; the
// inside's mean excess over the single bounce is above 4 of its standard errors (measured:
// rho 0.999 0.766 L +- 0.0005, rho 0.5 0.059 L +- 0.0023; counting the sky after the first bounce
// only gives -0.002 and fails), and no inside pixel is more than 5 of its own standard errors
// below it.
TEST(ReferenceModels, OpenBoxUnderTheSkyStaysBelowLAndAboveTheSingleBounce) {
    for (const float rho : {0.999f, 0.5f}) {
        const fs::path dir = test::scratchDir("reference_open_box_" + std::to_string(int(rho * 1000)));
        const fs::path scene = writeScene(dir, {openBox(rho)}, kBoxCamera);
        const uint32_t size = 40;
        const Reference r = reference(dir, scene, "--width " + std::to_string(size) + " --samples 64");
        ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
        const Camera camera = loadScene(scene).cameras.at(0);
        const glm::dvec3 opening[4] = {{-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}};
        std::vector<size_t> inside;
        std::vector<double> single(size_t(size) * size, 0.0);
        size_t skyPixels = 0;
        for (uint32_t y = 0; y < size; ++y)
            for (uint32_t x = 0; x < size; ++x) {
                const size_t i = size_t(y) * size + x;
                for (int c = 0; c < 3; ++c) ASSERT_LE(r.image.rgb[3 * i + c], 1.0f + 1e-6f) << x << "," << y;
                const BoxHit hit = traceOpenBox(primaryRay(camera, size, size, float(x) + 0.5f, float(y) + 0.5f));
                // luz reference integrates over the pixel: only pixels wholly of one kind (their
                // corners' rays agree with the centre's) are checked.
                bool whole = true;
                for (const glm::vec2 corner : {glm::vec2(0.01f), glm::vec2(0.99f, 0.01f), glm::vec2(0.01f, 0.99f), glm::vec2(0.99f)})
                    whole = whole && traceOpenBox(primaryRay(camera, size, size, float(x) + corner.x, float(y) + corner.y)).kind ==
                                         hit.kind;
                if (!whole) continue;
                if (hit.kind == BoxHit::sky) {
                    ++skyPixels;
                    EXPECT_EQ(red(r.image, i), 1.0f) << x << "," << y << " sees no surface";
                    EXPECT_EQ(red(r.error, i), 0.0f);
                } else if (hit.kind == BoxHit::inside) {
                    inside.push_back(i);
                    single[i] = rho * std::abs(pointToPolygonFormFactor(hit.point, hit.normal, opening));
                    EXPECT_GT(red(r.image, i), single[i] - 5.0 * red(r.error, i) - 1e-6) << x << "," << y;
                }
            }
        EXPECT_GT(skyPixels, size_t(size) * size / 5);
        EXPECT_GT(inside.size(), size_t(size) * size / 5);
        const MeanEstimate excess = meanOver(r, inside, [&](size_t i) { return red(r.image, i) - single[i]; });
        const MeanEstimate level = meanOver(r, inside, [&](size_t i) { return red(r.image, i); });
        std::printf("open box rho %.3f: %zu inside pixels, mean %.4f +- %.4f, above the single bounce by %.4f +- %.4f; "
                    "%zu sky pixels\n",
                    rho, inside.size(), level.mean, level.standardError, excess.mean, excess.standardError, skyPixels);
        EXPECT_GT(excess.mean, 4.0 * excess.standardError) << rho;
        EXPECT_LE(level.mean, 1.0) << rho;
    }
}

// tests/data/wild/two_scenes.gltf: scene 0 the grey floor (rho 0.8), scene 1 (the file's default)
// the same floor in red (0.8, 0.1, 0.1), each under the same white light. The floor sees only the
// black light, so each sample's channels are in proportion to rho: G / R is 1 in scene 0 and
// 0.125 in scene 1 (1e-4 for float rounding), and R agrees between the two within 4 standard
// errors of the difference. A lit scene gets no sky: the rows above the floor read 0.
TEST(ReferenceModels, SceneOptionChoosesTheGltfScene) {
    const fs::path file = test::dataPath("wild/two_scenes.gltf");
    std::vector<Reference> runs;
    for (const char* args : {"--scene 0", "--scene 1", ""}) {
        const fs::path dir = test::scratchDir(std::string("reference_two_scenes_") + (args[0] ? args + 8 : "default"));
        runs.push_back(reference(dir, file, std::string("--width 24 --samples 64 ") + args));
        ASSERT_EQ(runs.back().run.exitCode, 0) << runs.back().run.output;
        EXPECT_EQ(runs.back().stats["sky"].get<double>(), 0.0);
    }
    EXPECT_EQ(runs[0].stats["scene_index"], 0);
    EXPECT_EQ(runs[1].stats["scene_index"], 1);
    EXPECT_EQ(runs[2].stats["scene_index"], 1);
    EXPECT_EQ(runs[2].image.rgb, runs[1].image.rgb);  // the file's default scene is scene 1
    const ImageRGB& grey = runs[0].image;
    const ImageRGB& redFloor = runs[1].image;
    std::vector<size_t> lit;
    for (size_t i = 0; i < size_t(grey.width) * grey.height; ++i)
        if (red(grey, i) > 0.0f && red(redFloor, i) > 0.0f) lit.push_back(i);
    ASSERT_GT(lit.size(), size_t(grey.width) * grey.height / 4);
    for (size_t i : lit) {
        EXPECT_NEAR(grey.rgb[3 * i + 1] / grey.rgb[3 * i], 1.0, 1e-4);
        EXPECT_NEAR(redFloor.rgb[3 * i + 1] / redFloor.rgb[3 * i], 0.125, 1e-4);
    }
    double difference = 0.0, variance = 0.0;
    for (size_t i : lit) {
        difference += double(red(redFloor, i)) - red(grey, i);
        variance += std::pow(red(runs[0].error, i), 2.0) + std::pow(red(runs[1].error, i), 2.0);
    }
    EXPECT_LT(std::abs(difference), 4.0 * std::sqrt(variance));
    for (uint32_t x = 0; x < grey.width; ++x) EXPECT_EQ(red(grey, x), 0.0f) << "top row, x " << x;
}

// The free camera: --eye/--look-at/--up/--yfov on a file whose glTF camera is elsewhere give the
// image of a file whose camera is at that pose (the same rays up to float rounding of the two ways
// of building the basis, and the same random streams: measured identical; tolerance 1e-3 relative
// L1 for a path that grazes an edge), and the geometry lands where luz render puts it: the same
// pixels see the sky (read L exactly) in both (measured: all 494 the same; up to 1 % of the pixels
// may differ on the silhouette's edge). Ignoring the pose gives 0.39 and 225 pixels.
TEST(ReferenceModels, FreeCameraGivesTheViewOfAGltfCameraThereAndRendersSilhouette) {
    const fs::path dir = test::scratchDir("reference_free_camera");
    const test::GltfCamera elsewhere{{3.0f, 1.0f, 0.2f}, {0.0f, 0.5f, 0.0f}, 0.6f};
    const test::GltfCamera pose{{0.4f, 2.4f, 1.5f}, {0.0f, 0.3f, 0.0f}, 0.7f};
    const std::string free = "--eye 0.4,2.4,1.5 --look-at 0,0.3,0 --up 0,1,0 --yfov " +
                             std::to_string(glm::degrees(double(pose.yfov)));
    const fs::path other = dir / "other", there = dir / "there";
    fs::create_directories(other), fs::create_directories(there);
    const std::vector<test::GltfMesh> meshes = {openBox(0.5f)};
    const fs::path otherScene = writeScene(other, meshes, elsewhere), thereScene = writeScene(there, meshes, pose);
    const std::string size = " --width 32 --samples 16";
    const Reference posed = reference(other, otherScene, free + size);
    const Reference glTF = reference(there, thereScene, size);
    ASSERT_EQ(posed.run.exitCode, 0) << posed.run.output;
    ASSERT_EQ(glTF.run.exitCode, 0) << glTF.run.output;
    ASSERT_EQ(posed.image.rgb.size(), glTF.image.rgb.size());
    double diff = 0.0, sum = 0.0;
    for (size_t i = 0; i < glTF.image.rgb.size(); ++i)
        diff += std::abs(double(posed.image.rgb[i]) - glTF.image.rgb[i]), sum += glTF.image.rgb[i];
    std::printf("free pose against the glTF camera: relative L1 %.3g\n", diff / sum);
    EXPECT_LT(diff / sum, 1e-3);

    const auto rendered = test::runLuz("render " + otherScene.string() + " -o " + (other / "render.exr").string() +
                                       " " + free + " --width 32 --spp 16 --device cpu --hemicube 32 --max-patches 100 --quiet");
    ASSERT_EQ(rendered.exitCode, 0) << rendered.output;
    const ImageRGB render = readExr(other / "render.exr");
    ASSERT_EQ(render.rgb.size(), posed.image.rgb.size());
    size_t sky = 0, mismatched = 0;
    for (size_t i = 0; i < size_t(render.width) * render.height; ++i) {
        const bool a = red(render, i) == 1.0f, b = red(posed.image, i) == 1.0f;
        sky += b;
        mismatched += a != b;
    }
    std::printf("sky pixels: %zu, %zu differ from luz render's\n", sky, mismatched);
    EXPECT_GT(sky, size_t(render.width) * render.height / 5);
    EXPECT_LE(mismatched, size_t(render.width) * render.height / 100);
}

}  // namespace
}  // namespace luz
