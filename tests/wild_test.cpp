// Scenes from the wild (issue 10): the glTF files tools/make_wild_scenes.py writes into
// tests/data/wild/ rendered through `luz render`, each held to what its image and stats must show.
// Most encode the same lit floor (floor_list.gltf, the reference) another way: strips, fans, no
// indices, sparse or quantized positions, a mirroring node, skins, morph targets, extra point and
// line primitives, unknown optional extensions, 8192 small triangles. Each must give the
// reference's triangles (or budget) and its image. Others hold textures (checker floors, straight
// and in a mirror), units (the Cornell box in mm and km, no camera) and no lights (the sky).
//
// Image metric: relative L1 difference, sum |a - b| / sum |b| over every pixel and channel. The same
// triangles meshed the same way are solved identically (same patches, same shooting order), so the
// tolerance is 1e-4 (float rounding of positions that went through another encoding). The fan is a
// different triangulation of the floor (another patch mesh, same surface), held to 5 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "raytrace/light/sky_light.h"
#include "raytrace/whitted_cpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

namespace fs = std::filesystem;
using test::runLuz;

const std::string kSettings = " --device cpu --width 64 --height 64 --hemicube 32 --max-patches 150";
const std::string kTextured = " --device cpu --width 64 --height 64 --hemicube 32 --patch-size 0.25";

fs::path wild(const std::string& name) { return test::dataPath("wild/" + name); }

struct Rendered {
    test::RunResult run;
    ImageRGB image;
    nlohmann::json stats;
};

Rendered render(const std::string& scene, const std::string& extra = "", const std::string& settings = kSettings) {
    const fs::path dir = test::scratchDir("wild_" + fs::path(scene).stem().string());
    Rendered r;
    r.run = runLuz("render " + wild(scene).string() + " -o " + (dir / "out.exr").string() + " --stats " +
                   (dir / "stats.json").string() + settings + extra);
    if (r.run.exitCode != 0) return r;
    r.image = readExr(dir / "out.exr");
    std::ifstream in(dir / "stats.json");
    r.stats = nlohmann::json::parse(in);
    return r;
}

double relativeL1(const ImageRGB& a, const ImageRGB& b) {
    if (a.rgb.size() != b.rgb.size() || a.rgb.empty()) return 1e30;
    double diff = 0.0, sum = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        diff += std::abs(double(a.rgb[i]) - double(b.rgb[i]));
        sum += std::abs(double(b.rgb[i]));
    }
    return sum > 0.0 ? diff / sum : 1e30;
}

// Mean radiance (all channels) over the image's lower half, where the reference camera sees the
// floor (its upper 16 rows) and the void in front of it.
double lowerHalfMean(const ImageRGB& image) {
    double sum = 0.0;
    size_t n = 0;
    for (uint32_t y = image.height / 2; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x, ++n)
            for (int c = 0; c < 3; ++c) sum += image.rgb[3 * (size_t(y) * image.width + x) + size_t(c)];
    return n ? sum / double(3 * n) : 0.0;
}

size_t count(const std::string& text, const std::string& phrase) {
    size_t n = 0;
    for (size_t at = text.find(phrase); at != std::string::npos; at = text.find(phrase, at + 1)) ++n;
    return n;
}

const Rendered& reference() {
    static const Rendered r = render("floor_list.gltf");
    return r;
}

TEST(Wild, TheCommittedFilesAreWhatTheGeneratorWrites) {
    LUZ_REQUIRE_TOOL(std::system("python3 --version > /dev/null 2>&1") == 0, "python3 is not installed");
    const fs::path dir = test::scratchDir("wild_generate");
    const std::string script = (fs::path(LUZ_TEST_DATA_DIR) / "../../tools/make_wild_scenes.py").string();
    ASSERT_EQ(std::system(("python3 " + script + " " + dir.string()).c_str()), 0);
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        ++files;
        std::ifstream a(entry.path()), b(wild(entry.path().filename().string()));
        const std::string made((std::istreambuf_iterator<char>(a)), {}), kept((std::istreambuf_iterator<char>(b)), {});
        EXPECT_EQ(made, kept) << entry.path().filename() << " differs: run tools/make_wild_scenes.py";
    }
    EXPECT_EQ(files, size_t(std::distance(fs::directory_iterator(wild("")), fs::directory_iterator())));
}

// The floor (rho 0.8) sees nothing but the light, a black 0.5 m square of L_e = 1 at y = 1 facing
// down, so each floor point reads rho L_e F, F its form factor to the square (Lambert's closed form,
// no interreflection: F = 0.0735 at the centre, radiance 0.0588 there; this comment used to say
// sin^2 of a half-angle ~ 0.19, radiance 0.15, and the test took 0.01 to 0.5), and the void around
// it reads 0. The lower half's exact mean follows from the pixel centres' rays (where each meets
// the floor; 0 where it misses it, the lower 16 rows): 0.0105. `luz reference` (the same camera and
// pixels) must give it within 4 of its own standard errors (measured 0.5 of them off); luz render
// within those plus 2 % for its Gouraud shading of a smooth falloff (measured +1.0 % with kSettings'
// ~110 patches, +0.8 % at 520 and 2260: the rows at the floor's near edge read up to 16 % high,
// those at its centre 2 % low, with any hemicube from 32 to 512).
TEST(Wild, TheReferenceFloorIsLit) {
    const Rendered& ref = reference();
    ASSERT_EQ(ref.run.exitCode, 0) << ref.run.output;
    EXPECT_EQ(ref.stats["triangles"], 10);  // 8 floor, 2 light
    const Scene scene = loadScene(wild("floor_list.gltf"));
    const uint32_t size = 64;  // kSettings' image
    const glm::dvec3 light[4] = {{-0.25, 1, -0.25}, {0.25, 1, -0.25}, {0.25, 1, 0.25}, {-0.25, 1, 0.25}};
    double exact = 0.0;
    // Over each pixel's area (16 x 16 points), as luz reference integrates it.
    for (uint32_t y = size / 2; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x)
            for (int k = 0; k < 256; ++k) {
                const Ray ray = primaryRay(scene.cameras.at(0), size, size, float(x) + (float(k % 16) + 0.5f) / 16.0f,
                                           float(y) + (float(k / 16) + 0.5f) / 16.0f);
                const glm::dvec3 o(ray.origin), d(ray.dir), p = o - (o.y / d.y) * d;
                if (d.y < 0.0 && std::abs(p.x) <= 1.0 && std::abs(p.z) <= 1.0)
                    exact += 0.8 * std::abs(pointToPolygonFormFactor(p, glm::dvec3(0, 1, 0), light)) / 256.0;
            }
    exact /= double(size / 2) * size;

    const fs::path dir = test::scratchDir("wild_floor_reference");
    const auto traced = runLuz("reference " + wild("floor_list.gltf").string() + " -o " + (dir / "ref.exr").string() +
                               " --width 64 --height 64 --samples 32 --quiet");
    ASSERT_EQ(traced.exitCode, 0) << traced.output;
    const ImageRGB image = readExr(dir / "ref.exr"), error = readExr(dir / "ref.stderr.exr");
    // The channels of a grey pixel share their paths: their errors add linearly (3 x 3 per pixel).
    double variance = 0.0;
    size_t n = 0;
    for (uint32_t y = size / 2; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x, ++n)
            for (int c = 0; c < 3; ++c)
                variance += 3.0 * std::pow(error.rgb[3 * (size_t(y) * size + x) + size_t(c)], 2.0);
    const double standardError = std::sqrt(variance) / double(3 * n);
    std::printf("floor, lower half: exact %.5f, reference %.5f +- %.5f, luz render %.5f\n", exact, lowerHalfMean(image),
                standardError, lowerHalfMean(ref.image));
    EXPECT_GT(standardError, 0.0);
    EXPECT_NEAR(lowerHalfMean(image), exact, 4.0 * standardError + 1e-5 * exact);
    EXPECT_NEAR(lowerHalfMean(ref.image), exact, 4.0 * standardError + 0.02 * exact);
}

TEST(Wild, EveryEncodingOfTheFloorGivesTheReference) {
    const Rendered& ref = reference();
    ASSERT_EQ(ref.run.exitCode, 0) << ref.run.output;
    struct Case {
        const char* file;
        const char* warning;  // a phrase the one warning must contain, or nullptr for none
        double tolerance;
        bool samePatches;
    };
    const Case cases[] = {
        {"floor_strip.gltf", nullptr, 1e-4, true},
        {"floor_nonindexed.gltf", nullptr, 1e-4, true},
        {"floor_sparse.gltf", nullptr, 1e-4, true},
        {"floor_quantized.gltf", nullptr, 1e-4, true},
        {"floor_mirrored.gltf", nullptr, 1e-4, true},
        {"floor_skinned.gltf", "skinned meshes render in their bind pose", 1e-4, true},
        {"floor_morph.gltf", "morph targets are not applied", 1e-4, true},
        {"floor_points_lines.gltf", "3 point/line primitives skipped", 1e-4, true},
        {"floor_fan.gltf", nullptr, 0.05, false},
    };
    for (const Case& c : cases) {
        const Rendered r = render(c.file);
        ASSERT_EQ(r.run.exitCode, 0) << c.file << ": " << r.run.output;
        EXPECT_EQ(r.stats["triangles"], ref.stats["triangles"]) << c.file;
        if (c.samePatches) EXPECT_EQ(r.stats["patches"], ref.stats["patches"]) << c.file;
        EXPECT_LT(relativeL1(r.image, ref.image), c.tolerance) << c.file;
        // Faces the right way: a floor facing down would be culled and unlit (lower half black).
        EXPECT_GT(lowerHalfMean(r.image), 0.9 * lowerHalfMean(ref.image)) << c.file;
        EXPECT_EQ(count(r.run.output, "warning"), c.warning ? 1u : 0u) << c.file << ": " << r.run.output;
        if (c.warning) EXPECT_NE(r.run.output.find(c.warning), std::string::npos) << c.file << ": " << r.run.output;
    }
}

TEST(Wild, NothingToDrawIsExitOne) {
    const fs::path dir = test::scratchDir("wild_nothing");
    const auto r = runLuz("render " + wild("nothing_to_draw.gltf").string() + " -o " + (dir / "x.exr").string() + kSettings);
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("nothing_to_draw.gltf: nothing to draw: scene 0 has no triangles (3 point/line primitives "
                            "skipped)"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

TEST(Wild, RequiredExtensionsLuzCannotHonourAreExitOneNamingThem) {
    for (const auto& [file, extension] : std::map<std::string, std::string>{
             {"ext_required_draco.gltf", "KHR_draco_mesh_compression"},
             {"ext_required_meshopt.gltf", "EXT_meshopt_compression"}}) {
        const fs::path dir = test::scratchDir("wild_required");
        const auto r = runLuz("render " + wild(file).string() + " -o " + (dir / "x.exr").string() + kSettings);
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_NE(r.output.find(file + ": required extension '" + extension + "' is not supported"), std::string::npos)
            << r.output;
        EXPECT_FALSE(fs::exists(dir / "x.exr"));
    }
}

TEST(Wild, UnknownOptionalExtensionsAreIgnoredWithOneWarningEach) {
    const Rendered r = render("ext_optional_unknown.gltf");
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    EXPECT_EQ(count(r.run.output, "warning"), 2u) << r.run.output;
    EXPECT_EQ(count(r.run.output, "'EXT_luz_future_a' is not supported and is ignored"), 1u) << r.run.output;
    EXPECT_EQ(count(r.run.output, "'EXT_luz_future_b' is not supported and is ignored"), 1u) << r.run.output;
    EXPECT_LT(relativeL1(r.image, reference().image), 1e-4);
}

TEST(Wild, SceneChoice) {
    // The file's `scene` is 1, a red floor: red dominates the floor's pixels.
    const Rendered red = render("two_scenes.gltf");
    ASSERT_EQ(red.run.exitCode, 0) << red.run.output;
    EXPECT_EQ(red.stats["scene_index"], 1);
    double r = 0.0, g = 0.0;
    for (size_t i = 0; i < red.image.rgb.size(); i += 3) r += red.image.rgb[i], g += red.image.rgb[i + 1];
    EXPECT_GT(r, 4.0 * g) << "rho (0.8, 0.1, 0.1) under a white light";
    // --scene 0 is the reference floor.
    const Rendered grey = render("two_scenes.gltf", " --scene 0");
    ASSERT_EQ(grey.run.exitCode, 0) << grey.run.output;
    EXPECT_EQ(grey.stats["scene_index"], 0);
    EXPECT_LT(relativeL1(grey.image, reference().image), 1e-4);
    // A scene the file lacks: a usage error (exit 2) that says how many there are.
    const auto bad = runLuz("render " + wild("two_scenes.gltf").string() + " -o " +
                            (test::scratchDir("wild_scene2") / "x.exr").string() + kSettings + " --scene 2");
    EXPECT_EQ(bad.exitCode, 2) << bad.output;
    EXPECT_NE(bad.output.find("--scene 2: the file has 2 scenes (0..1)"), std::string::npos) << bad.output;
}

// The same Cornell box in millimetres and in kilometres (a factor 1e6 apart), no camera in either:
// default meshing follows the scene's size, so both give the same patches, and the default view
// frames the bounds the same way, so the images agree (relative L1 below 1e-3: the two are solved
// on float positions 1e6 apart in scale, whose rounding differs).
TEST(Wild, MillimetresAndKilometresGiveTheSamePatchesAndImage) {
    const Rendered mm = render("box_mm.gltf");
    const Rendered km = render("box_km.gltf");
    ASSERT_EQ(mm.run.exitCode, 0) << mm.run.output;
    ASSERT_EQ(km.run.exitCode, 0) << km.run.output;
    EXPECT_EQ(mm.stats["patches"], km.stats["patches"]);
    EXPECT_GT(mm.stats["patches"].get<int>(), 100);  // the budget was used, not one patch per wall
    EXPECT_LT(relativeL1(km.image, mm.image), 1e-3);
    // The box is open towards -Z and its walls face inwards: the default view looks in through the
    // open side (from +Z it would see the backs of one-sided walls and cull them), so most pixels
    // see a lit wall.
    size_t lit = 0;
    for (size_t i = 0; i < mm.image.rgb.size(); i += 3) lit += mm.image.rgb[i] + mm.image.rgb[i + 1] > 0.01f;
    EXPECT_GT(double(lit) / double(mm.image.width * mm.image.height), 0.4);
    EXPECT_NE(mm.run.output.find("from the -Z side"), std::string::npos) << mm.run.output;
}

// Default meshing (MeshingOptions{}: luz render's default budget of 2000 patches, no --patch-size)
// follows the scene's size: the box in mm and in km gets the same patches, their areas in the
// ratio 1e12 (float rounding: relative 1e-4 on the total).
TEST(Wild, DefaultMeshingIsTheSameInMillimetresAndKilometres) {
    const Scene mm = loadScene(wild("box_mm.gltf")), km = loadScene(wild("box_km.gltf"));
    const PatchMesh a = meshScene(mm, MeshingOptions{}), b = meshScene(km, MeshingOptions{});
    EXPECT_EQ(a.size(), b.size());
    EXPECT_GT(a.size(), 1500u);
    EXPECT_LE(a.size(), 2000u);
    double areaA = 0.0, areaB = 0.0;
    for (const Patch& p : a.patches) areaA += p.area;
    for (const Patch& p : b.patches) areaB += p.area;
    EXPECT_NEAR(areaA / areaB, 1e12, 1e12 * 1e-4);
}

// With no camera, the default view frames the bounds: the whole floor is inside the image (no
// lit pixel on the border) and covers a good part of it.
TEST(Wild, TheDefaultViewFramesTheBounds) {
    const Rendered r = render("floor_nocamera.gltf");
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    const ImageRGB& im = r.image;
    size_t lit = 0, border = 0;
    for (uint32_t y = 0; y < im.height; ++y)
        for (uint32_t x = 0; x < im.width; ++x) {
            const float* p = &im.rgb[3 * (size_t(y) * im.width + x)];
            const bool on = p[0] + p[1] + p[2] > 0.0f;
            lit += on;
            border += on && (x == 0 || y == 0 || x + 1 == im.width || y + 1 == im.height);
        }
    EXPECT_EQ(border, 0u);
    EXPECT_GT(double(lit) / double(im.width * im.height), 0.15);
}

// Textures (issue 10 item 2) in the image. checker_floor: a 1 m floor with an 8 x 8 checker of
// linear 1 and 0.0513 (nearest filtering) seen straight down, 0.8 m of it across 64 pixels (10
// pixels a check); patches of 0.25 m cover 2 x 2 checks. A patch-constant reflectance would show
// neighbouring checks alike; luz shows irradiance x texel reflectance, so neighbouring check
// centres differ by the texels' ratio 19.5, times the irradiance's change over 1/8 m (the light is
// 0.8 m up: under 25 % between neighbours).
struct CheckCentres {
    std::vector<double> light, dark;  // radiance at check centres, paired with a neighbour
    std::vector<double> ratio;        // light / dark for horizontally neighbouring centres
};

CheckCentres checkCentres(const ImageRGB& im) {
    // Camera at y = 1.5 looking down -Y with up = -Z: image x runs along +X, image y along +Z;
    // 30-degree field: the image spans 2 * 1.5 * tan(15 deg) = 0.804 m.
    const double span = 2.0 * 1.5 * std::tan(15.0 * M_PI / 180.0);
    auto pixel = [&](double x, double z) {
        const int px = int((x / span + 0.5) * im.width), py = int((z / span + 0.5) * im.height);
        return double(im.rgb[3 * (size_t(py) * im.width + size_t(px)) + 1]);
    };
    CheckCentres out;
    for (int j = 1; j < 7; ++j)
        for (int i = 1; i < 6; ++i) {
            const double x = (i + 0.5) / 8.0 - 0.5, z = (j + 0.5) / 8.0 - 0.5;
            const double a = pixel(x, z), b = pixel(x + 0.125, z);
            const bool aLight = (i + j) % 2 == 0;
            out.ratio.push_back(aLight ? a / b : b / a);
        }
    return out;
}

TEST(Wild, TexturedFloorShowsTheCheckerFinerThanItsPatches) {
    const Rendered r = render("checker_floor.gltf", "", kTextured);
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    EXPECT_EQ(r.stats["patches"], 20);  // 16 on the floor (2 x 2 checks each), 4 on the light
    const double texelRatio = 1.0 / std::pow((64.0 / 255.0 + 0.055) / 1.055, 2.4);
    const CheckCentres c = checkCentres(r.image);
    ASSERT_FALSE(c.ratio.empty());
    // With --direct pixel each centre's direct light is its own point's, a 16-sample estimate (a few
    // per cent of noise) on top of the irradiance's change: the light check's bound widens to 1.3
    // (measured 15.59 at the worst centre, the texel ratio over 1.251).
    for (double ratio : c.ratio) {
        EXPECT_GT(ratio, texelRatio / 1.3);
        EXPECT_LT(ratio, texelRatio * 1.25);
    }
}

// Seen in checker_mirror's mirror: light / dark at each inner check centre against the mean of its
// two horizontal neighbours, which cancels the irradiance's linear change across the three.
std::vector<double> checkContrast(const ImageRGB& im) {
    const double span = 2.0 * 1.5 * std::tan(15.0 * M_PI / 180.0);
    auto pixel = [&](double x, double z) {  // image x along +X, image rows along -Z
        const int px = int((x / span + 0.5) * im.width), py = int((-z / span + 0.5) * im.height);
        return double(im.rgb[3 * (size_t(py) * im.width + size_t(px)) + 1]);
    };
    std::vector<double> out;
    for (int j = 1; j < 7; ++j)
        for (int i = 2; i < 6; ++i) {  // the neighbours of columns 1 and 6 lie outside the image
            const double x = (i + 0.5) / 8.0 - 0.5, z = (j + 0.5) / 8.0 - 0.5;
            const double centre = pixel(x, z), sides = 0.5 * (pixel(x - 0.125, z) + pixel(x + 0.125, z));
            out.push_back((i + j) % 2 == 0 ? centre / sides : sides / centre);
        }
    return out;
}

// The same checker seen in a mirror (checker_mirror.gltf): every pixel is a ray-pass hit, and the
// ray pass shows irradiance x texel reflectance at the floor as the raster pass does, on both
// devices. The light hangs beside the floor, so irradiance changes fast across it; checkContrast
// cancels its linear part. Each contrast within a factor 1.25 of the texels' 19.5 (measured 17.3
// to 22.3; patch-constant reflectance at the hits, as before textures reached the ray pass, gave
// 0.89 to 1.14). The two tracers agree to float rounding (relative L1 below 1e-4).
// Pixel centres (--spp 1): one mirror ray a pixel, each showing the texel it lands on (subpixel
// samples would blend the checks' edges into the pixels measured).
TEST(Wild, MirrorShowsTheCheckerFinerThanItsPatches) {
    const Rendered cpu = render("checker_mirror.gltf", " --spp 1", kTextured);
    const Rendered gpu = render("checker_mirror.gltf", " --spp 1 --device gpu", kTextured);
    ASSERT_EQ(cpu.run.exitCode, 0) << cpu.run.output;
    ASSERT_EQ(gpu.run.exitCode, 0) << gpu.run.output;
    EXPECT_EQ(cpu.stats["ray_pass"]["reflection_rays"], 64 * 64) << cpu.stats.dump();  // every pixel sees the mirror
    const double texelRatio = 1.0 / std::pow((64.0 / 255.0 + 0.055) / 1.055, 2.4);
    for (const Rendered* r : {&cpu, &gpu}) {
        const std::vector<double> ratios = checkContrast(r->image);
        ASSERT_EQ(ratios.size(), 24u);
        for (double ratio : ratios) {
            EXPECT_GT(ratio, texelRatio / 1.25);
            EXPECT_LT(ratio, texelRatio * 1.25);
        }
    }
    EXPECT_LT(relativeL1(gpu.image, cpu.image), 1e-4);
}

TEST(Wild, TextureTransformAndTexcoordSetGiveTheSameImage) {
    const Rendered plain = render("checker_floor.gltf", "", kTextured);
    const Rendered moved = render("checker_transformed.gltf", "", kTextured);
    ASSERT_EQ(plain.run.exitCode, 0) << plain.run.output;
    ASSERT_EQ(moved.run.exitCode, 0) << moved.run.output;
    // Nearest lookups at check edges may round to the other side for a pixel or two: 1 %.
    EXPECT_LT(relativeL1(moved.image, plain.image), 0.01);
}

// An emissive checker floor and nothing else: a flat floor sees none of itself, so each pixel is
// the texel's emission, L_e = emissiveFactor 1 x texel (1 or 0.0513), to float rounding.
TEST(Wild, EmissiveTextureIsShownTexelByTexel) {
    const Rendered r = render("emissive_checker.gltf", "", kTextured);
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    const double dark = std::pow((64.0 / 255.0 + 0.055) / 1.055, 2.4);
    const double span = 2.0 * 1.5 * std::tan(15.0 * M_PI / 180.0);
    for (int j = 1; j < 7; ++j)
        for (int i = 1; i < 7; ++i) {
            const double x = (i + 0.5) / 8.0 - 0.5, z = (j + 0.5) / 8.0 - 0.5;
            const int px = int((x / span + 0.5) * r.image.width), py = int((z / span + 0.5) * r.image.height);
            const double le = (i + j) % 2 == 0 ? 1.0 : dark;
            EXPECT_NEAR(r.image.rgb[3 * (size_t(py) * r.image.width + size_t(px))], le, 1e-4) << i << " " << j;
        }
}

// Triangle budgets (item 4): floor_fine is the reference floor as 8192 triangles of 3 cm; with a
// budget of 150 patches its triangles are grouped (not one patch each), the patch count is the
// reference's budget use, and the image is the reference's: relative L1 below 5 %, the fan's bound
// (measured 3.2 %: grouped patches are other shapes than the reference's grid, and their vertex
// values are Shepard-interpolated).
TEST(Wild, ManySmallTrianglesAreGroupedIntoTheBudget) {
    const Rendered r = render("floor_fine.gltf");
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    EXPECT_EQ(r.stats["triangles"], 8194);
    EXPECT_LE(r.stats["patches"].get<int>(), 150);
    EXPECT_GE(r.stats["patches"].get<int>(), 100);  // the budget is used, not a handful of patches
    EXPECT_GT(r.stats["grouped_patches"].get<int>(), 50);
    EXPECT_LT(relativeL1(r.image, reference().image), 0.05);
}

// No lights (item 5): unlit_box_on_floor has no emitter and no punctual light, so a uniform sky of
// radiance --sky L lights it, announced once. Its box's top sees nothing but sky: B / pi = rho L
// (rho 0.8) within 1e-4 (the top's B is E = rho pi L F_sky with F_sky = 1 exactly: nothing to
// solve); the camera's top rows look past the floor into the
// sky itself (L exactly). The image is linear in L: --sky 2 doubles it (relative L1 below 1e-5).
TEST(Wild, UnlitSceneIsLitByTheSkyAndSaysSoOnce) {
    // Jacobi: progressive refinement adds Cohen et al.'s ambient term for display, which in an open
    // scene lifts the box top above rho L by rho times the unshot estimate (measured 0.35 %).
    const Rendered one = render("unlit_box_on_floor.gltf", " --solver jacobi");
    const Rendered two = render("unlit_box_on_floor.gltf", " --solver jacobi --sky 2");
    ASSERT_EQ(one.run.exitCode, 0) << one.run.output;
    ASSERT_EQ(two.run.exitCode, 0) << two.run.output;
    EXPECT_EQ(count(one.run.output, "added a uniform sky of radiance 1"), 1u) << one.run.output;
    EXPECT_EQ(count(one.run.output, "uniform sky"), 1u) << one.run.output;
    EXPECT_EQ(count(one.run.output, "warning"), 0u) << one.run.output;
    EXPECT_EQ(one.stats["sky"], 1.0);
    // Camera at (0, 1.6, 2.6) looking at the origin, 50-degree field: the box top (y = 0.5, |z| <
    // 0.25) covers rows 20 to 23 of column 32; row 0 looks 6.6 degrees down, past the floor's far
    // edge (13.8 m away at that angle).
    for (uint32_t y = 20; y <= 23; ++y) EXPECT_NEAR(one.image.at(32, y).x, 0.8, 1e-4) << y;
    for (uint32_t x = 0; x < 64; x += 9) EXPECT_NEAR(one.image.at(x, 0).y, 1.0, 1e-6) << x;
    ImageRGB half = two.image;
    for (float& v : half.rgb) v *= 0.5f;
    EXPECT_LT(relativeL1(half, one.image), 1e-5);
}

// Rays that leave the scene see the sky: unlit_mirror is the reference floor as a perfect mirror
// (k_r = 1, rho = 0) under the sky, so every pixel, mirror or background, reads L (1e-5, float
// rounding of k_r), on both ray-pass devices.
TEST(Wild, UnlitMirrorShowsTheSkyOnBothDevices) {
    for (const char* device : {"cpu", "gpu"}) {
        const Rendered r = render("unlit_mirror.gltf", std::string(" --sky 0.75 --device ") + device);
        ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
        EXPECT_GT(r.stats["ray_pass"]["reflection_rays"].get<int>(), 64 * 64 / 4) << device;  // the floor is in view
        for (size_t i = 0; i < r.image.rgb.size(); ++i) ASSERT_NEAR(r.image.rgb[i], 0.75f, 1e-5f) << device << " " << i;
    }
}

// A closed room with no light: no surface sees the sky, so it stays black, with a warning.
TEST(Wild, ClosedUnlitSceneStaysBlackWithAWarning) {
    const Rendered r = render("closed_room_unlit.gltf");
    ASSERT_EQ(r.run.exitCode, 0) << r.run.output;
    EXPECT_EQ(count(r.run.output, "warning"), 1u) << r.run.output;
    EXPECT_NE(r.run.output.find("a closed scene): the image will be black"), std::string::npos) << r.run.output;
    EXPECT_EQ(r.stats["sky_fraction"], 0.0);
    for (float v : r.image.rgb) ASSERT_EQ(v, 0.0f);
}

// The sky is what the hemicube cells that see no surface see: F_i,sky, measured by visibility rays
// (raytrace/light/sky_light.h), equals 1 - sum_j F_ij of patch i's hemicube in unlit_box_on_floor (no
// back face is in sight of any patch there, so every cell that sees nothing sees the sky). Per
// patch within 0.06: the hemicube looks from the patch centre, the rays from 16 points over the
// patch, which differ most on floor patches beside the box (measured worst 0.049); area-weighted
// means within 0.005 (measured 0.0022).
TEST(Wild, HemicubeCellsThatSeeNoSurfaceSeeTheSky) {
    const Scene scene = loadScene(wild("unlit_box_on_floor.gltf"));
    MeshingOptions m;
    m.patchSize = 0.25f;
    const PatchMesh mesh = meshScene(scene, m);
    const SkyLight sky = computeSkyLight(scene, mesh, SkyOptions{1.0});
    HemicubeSettings settings;
    settings.resolution = 64;
    const HemicubeCpu hemicube(mesh, settings);
    std::vector<float> row(mesh.size());
    double area = 0.0, rays = 0.0, cells = 0.0, worst = 0.0;
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        hemicube.formFactorRow(i, row);
        double seen = 0.0;
        for (float f : row) seen += f;
        const double a = mesh.patches[i].area, open = 1.0 - seen;
        worst = std::max(worst, std::abs(open - sky.fraction[i]));
        EXPECT_NEAR(open, sky.fraction[i], 0.06) << "patch " << i;
        area += a, rays += a * sky.fraction[i], cells += a * open;
    }
    std::printf("sky fraction, rays vs hemicube cells: worst patch %.4f, area means %.4f vs %.4f\n", worst,
                rays / area, cells / area);
    EXPECT_NEAR(rays / area, cells / area, 0.005);
    EXPECT_GT(rays / area, 0.5);   // most of the floor and the box see the sky
    EXPECT_LT(rays / area, 0.99);  // and the box hides some of it from the floor
}

}  // namespace
}  // namespace luz
