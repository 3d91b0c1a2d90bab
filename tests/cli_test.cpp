// The command line contract (CONVENTIONS.md): exit status 0 / 1 / 2, one clear line naming the
// file on errors, no partial output, --stats JSON with the contract's fields.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "cli/options.h"
#include "render/output/exr_io.h"
#include "render/output/image_fit.h"
#include "support/test_support.h"

namespace luz {
namespace {

using test::runLuz;

const std::string kFast = " --quality draft --width 48 --height 48 --hemicube 16 --max-patches 120 --quiet";

TEST(Cli, BadArgumentsExitTwo) {
    EXPECT_EQ(runLuz("").exitCode, 2);
    EXPECT_EQ(runLuz("paint").exitCode, 2);
    EXPECT_EQ(runLuz("render --width abc").exitCode, 2);
    EXPECT_EQ(runLuz("render --width 0").exitCode, 2);
    EXPECT_EQ(runLuz("render --hemicube 33").exitCode, 2);
    EXPECT_EQ(runLuz("render --solver magic").exitCode, 2);
    EXPECT_EQ(runLuz("render --tolerance nan").exitCode, 2);
    // The range a number must lie in, as it is: 0 is not a tolerance (it read "[0.000000, 1.000000]").
    const auto tolerance = runLuz("render --tolerance 0");
    EXPECT_EQ(tolerance.exitCode, 2);
    EXPECT_NE(tolerance.output.find("--tolerance: expected a number in [1e-15, 1], got '0'"), std::string::npos)
        << tolerance.output;
    EXPECT_EQ(runLuz("render --frobnicate").exitCode, 2);
    EXPECT_EQ(runLuz("render --patch-size 0.1 --max-patches 10").exitCode, 2);
    EXPECT_EQ(runLuz("render -o out.png").exitCode, 2);
    const auto r = runLuz("render --width");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--width"), std::string::npos) << r.output;
    // luz bench hemicube's raster mode: anything but compute or raster is named.
    const auto mode = runLuz("bench hemicube --hemicube-raster magic");
    EXPECT_EQ(mode.exitCode, 2);
    EXPECT_NE(mode.output.find("--hemicube-raster"), std::string::npos) << mode.output;
}

// luz bench hemicube --hemicube-raster times that mode alone (beside the CPU reference, whose rows
// it is checked against), under the validation layer (test_main turns it on for children too).
TEST(Cli, BenchHemicubeTimesTheNamedRasterModeAlone) {
    const auto r = runLuz("bench hemicube --hemicube-raster compute --patches 60 --hemicube 16 --runs 1 --rows 8");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("| CPU reference |"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("| device, compute"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("| device, raster"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
}

TEST(Cli, HelpAndInfoSucceed) {
    const auto help = runLuz("--help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.output.find("--max-patches"), std::string::npos);
    const auto info = runLuz("info");
    EXPECT_EQ(info.exitCode, 0) << info.output;
    EXPECT_NE(info.output.find("Vulkan"), std::string::npos) << info.output;
}

TEST(Cli, MissingSceneIsExitOneNamingTheFile) {
    const auto dir = test::scratchDir("cli_missing");
    // Without the command the path is an unknown command: a usage error.
    EXPECT_EQ(runLuz((dir / "nope.gltf").string() + kFast).exitCode, 2);
    const auto r2 = runLuz("render " + (dir / "nope.gltf").string() + " -o " + (dir / "x.exr").string() + kFast);
    EXPECT_EQ(r2.exitCode, 1);
    EXPECT_NE(r2.output.find("nope.gltf"), std::string::npos) << r2.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

TEST(Cli, BadSceneLeavesNoOutputAndKeepsAGoodOne) {
    const auto dir = test::scratchDir("cli_bad_scene");
    test::writeFile(dir / "bad.gltf", "{ \"asset\": {\"version\": \"2.0\"}, \"scenes\": [ { \"nodes\": [] } ] }");
    test::writeFile(dir / "keep.exr", "previous good output");
    const auto r = runLuz("render " + (dir / "bad.gltf").string() + " -o " + (dir / "keep.exr").string() + kFast);
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("bad.gltf"), std::string::npos) << r.output;
    std::ifstream in(dir / "keep.exr");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(text, "previous good output");
    EXPECT_FALSE(std::filesystem::exists(dir / "keep.png"));
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

// Every file an image command writes is checked before the work, not only the one -o names: a
// directory where luz render's PNG or luz reference's PNG or standard-error EXR goes failed only
// after the whole solve or tracing (the rename's filesystem error). Exit 1 naming that file, no work, no output.
TEST(Cli, AnOutputsSiblingThatCannotBeWrittenFailsBeforeWork) {
    const auto dir = test::scratchDir("cli_sibling_dir");
    const struct {
        std::string command, blocked;
    } cases[] = {{"render", "x.png"}, {"reference", "x.png"}, {"reference", "x.stderr.exr"}};
    for (const auto& c : cases) {
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir / c.blocked);
        const auto r = runLuz(c.command + " " + test::scenePath("cornell_box.gltf").string() + " -o " +
                              (dir / "x.exr").string() + " --width 16 --samples 1 --quality draft");
        EXPECT_EQ(r.exitCode, 1) << c.command << ": " << r.output;
        EXPECT_NE(r.output.find((dir / c.blocked).string() + ": is a directory"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("patches"), std::string::npos) << "work before the check: " << r.output;
        EXPECT_EQ(r.output.find("path tracing"), std::string::npos) << "work before the check: " << r.output;
        EXPECT_FALSE(std::filesystem::exists(dir / "x.exr")) << c.command;
    }
}

// Two outputs, or an output and the scene, that are the same file are a usage error before any
// work: `--stats a.exr -o a.exr` wrote the stats over the image with exit 0, and `--stats` naming
// the scene would have written over the scene. The files already there are untouched. luz view's
// --screenshot and --stats likewise.
TEST(Cli, OutputsThatNameTheSameFileAreRefusedBeforeWork) {
    const auto dir = test::scratchDir("cli_same_file");
    const std::string scene = (dir / "scene.gltf").string();
    std::filesystem::copy_file(test::scenePath("cornell_box.gltf"), scene);
    test::writeFile(dir / "a.exr", "previous image");
    test::writeFile(dir / "a.png", "previous png");
    const std::string a = (dir / "a.exr").string(), png = (dir / "a.png").string();
    const std::string sub = (dir / "." / "a.exr").string();  // the same file spelt another way
    const struct {
        std::string command, args, named;
    } cases[] = {{"render", " -o " + a + " --stats " + a, "--stats and -o"},
                 {"render", " -o " + a + " --stats " + png, "--stats and the PNG beside -o"},
                 {"render", " -o " + a + " --stats " + sub, "--stats and -o"},
                 {"render", " -o " + a + " --stats " + scene, "--stats and the scene"},
                 {"reference", " -o " + a + " --stats " + (dir / "a.stderr.exr").string(),
                  "--stats and the standard error beside -o"},
                 // luz view checks before it opens a window (no display needed to see it).
                 {"view", " --screenshot " + png + " --stats " + a, "--stats and the EXR beside --screenshot"}};
    for (const auto& c : cases) {
        const auto r = runLuz(c.command + " " + scene + c.args + " --width 16 --samples 1 --quality draft");
        EXPECT_EQ(r.exitCode, 2) << c.args << ": " << r.output;
        EXPECT_NE(r.output.find(c.named + " name the same file"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("patches"), std::string::npos) << "work before the check: " << r.output;
    }
    std::ifstream image(dir / "a.exr"), shown(dir / "a.png");
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(image)), {}), "previous image");
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(shown)), {}), "previous png");
    EXPECT_EQ(std::filesystem::file_size(scene), std::filesystem::file_size(test::scenePath("cornell_box.gltf")));
}

// A node scaled to 0 is valid glTF, but leaves nothing with an area to light: exit 1, one line.
TEST(Cli, SceneScaledToZeroIsAClearError) {
    const auto dir = test::scratchDir("cli_scale0");
    std::ifstream in(test::scenePath("furnace_50.gltf"));
    auto doc = nlohmann::json::parse(in);
    for (auto& node : doc["nodes"])
        if (node.contains("mesh")) node["scale"] = {0.0, 0.0, 0.0};
    test::writeFile(dir / "flat.gltf", doc.dump());
    const auto r = runLuz("render " + (dir / "flat.gltf").string() + " -o " + (dir / "x.exr").string() + kFast);
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("flat.gltf"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

// Errors that name the real problem (issue 21): a directory given as the scene is not blamed on a
// -o that was never given; an image given as the scene is "not a glTF or GLB file", not a JSON
// parse exception. Both are scene errors: exit 1, nothing written.
TEST(Cli, ADirectoryOrAnImageGivenAsTheSceneSaysSo) {
    const auto dir = test::scratchDir("cli_not_a_scene");
    std::filesystem::create_directories(dir / "scenes");
    const auto folder = runLuz("render scenes/" + kFast, 60, "-C " + dir.string());
    EXPECT_EQ(folder.exitCode, 1) << folder.output;
    EXPECT_NE(folder.output.find("scenes/: a directory, not a glTF or GLB file"), std::string::npos) << folder.output;
    EXPECT_EQ(folder.output.find("-o"), std::string::npos) << folder.output;
    const std::string pngBytes = std::string("\x89PNG\r\n\x1a\n", 8) + std::string(32, '\0');
    test::writeFile(dir / "photo.png", pngBytes);
    test::writeFile(dir / "photo.gltf", pngBytes);  // renamed: the bytes decide
    // Without -o too: the default output's PNG beside it is then the scene itself (out/photo.png),
    // and what is wrong is still that it is not a scene.
    test::writeFile(dir / "out" / "photo.png", pngBytes);
    const auto inOut = runLuz("render out/photo.png" + kFast, 60, "-C " + dir.string());
    EXPECT_EQ(inOut.exitCode, 1) << inOut.output;
    EXPECT_NE(inOut.output.find("photo.png: not a glTF or GLB file (it is a PNG image)"), std::string::npos)
        << inOut.output;
    for (const std::string name : {"photo.png", "photo.gltf"}) {
        const auto r = runLuz("render " + (dir / name).string() + " -o " + (dir / "x.exr").string() + kFast);
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_NE(r.output.find(name + ": not a glTF or GLB file (it is a PNG image)"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("parse"), std::string::npos) << r.output;  // no parser exception
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

// An image the device cannot hold is refused before any work (no meshing, no solve), naming the
// largest size of the same aspect that fits; a bad argument for this device, exit 2. On lavapipe
// 16384 x 16384 (accepted by the option check) needs 21 GiB of raster targets; a GPU that holds
// them renders it (then nothing is asserted beyond success).
TEST(Cli, AnImageTheDeviceCannotHoldIsRefusedBeforeWork) {
    const auto dir = test::scratchDir("cli_too_large");
    const auto r = runLuz("render " + test::scenePath("cornell_box.gltf").string() +
                          " --quality draft --max-iterations 1 --width 16384 --height 16384 -o " + (dir / "big.exr").string());
    if (r.exitCode == 0) GTEST_SKIP() << "this device holds a 16384 x 16384 image";
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--width 16384 --height 16384"), std::string::npos) << r.output;
    const size_t at = r.output.find("the largest image of this aspect that fits is ");
    ASSERT_NE(at, std::string::npos) << r.output;
    unsigned w = 0, h = 0;
    ASSERT_EQ(std::sscanf(r.output.c_str() + at + 46, "%u x %u", &w, &h), 2) << r.output;
    EXPECT_EQ(w, h);  // the aspect kept
    EXPECT_GT(w, 0u);
    EXPECT_LT(w, 16384u);
    EXPECT_EQ(r.output.find("patches"), std::string::npos) << "meshed before the check:\n" << r.output;
    EXPECT_EQ(r.output.find("unshot"), std::string::npos) << "solved before the check:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "big.exr"));
}

// The host memory an image takes is what luz states for it (render/output/image_fit.h): the peak grows
// from 1024^2 to 2048^2 pixels by what imageHostBytes says, within 25 % (the peak RSS also holds
// allocator slack and the driver's own buffers; the scene and solve are the same at both sizes).
TEST(Cli, TheStatedHostMemoryOfAnImageIsWhatItTakes) {
#if LUZ_SANITIZED
    // Under AddressSanitizer the peak also holds its shadow memory, redzones and the quarantine of
    // freed blocks (measured 459 MiB for 360 stated): the release pass measures luz's own.
    GTEST_SKIP() << "AddressSanitizer's shadow and quarantine are part of the peak here";
#endif
    const auto dir = test::scratchDir("cli_host_memory");
    uint64_t peak[2] = {};
    for (int k = 0; k < 2; ++k) {
        const std::string w = k ? "2048" : "1024";
        // One light sample a pixel: the default path and its buffers, without the 4 million
        // pixels' 20 shadow rays each (74 s against 17 s at 2048^2 on a loaded 2-core machine);
        // --refine-spp 1 keeps the refinement's buffers without its 32 samples a refined pixel
        // (one light sample a pixel makes most of them disagree: 51 s against 21 s). --spp 2: the
        // buffers are per pixel, not per sample (the same peaks as --spp 4 within 0.4 %), and half
        // the samples (12.3 s against 8.1 s at 2048^2).
        const auto r = runLuz("render " + test::scenePath("cornell_box.gltf").string() +
                              " --quality draft --light-samples 1 --spp 2 --refine-spp 1 --device cpu --quiet --width " + w + " -o " +
                              (dir / (w + ".exr")).string() +
                              " --stats " + (dir / (w + ".json")).string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        std::ifstream in(dir / (w + ".json"));
        peak[k] = nlohmann::json::parse(in)["peak_host_bytes"].get<uint64_t>();
    }
    const bool lavapipe = runLuz("info").output.find("llvmpipe") != std::string::npos;
    const double stated = double(imageHostBytes(2048, 2048, lavapipe) - imageHostBytes(1024, 1024, lavapipe));
    const double measured = double(peak[1]) - double(peak[0]);
    std::printf("host memory from 1024^2 to 2048^2: measured %.0f MiB, stated %.0f MiB\n", measured / 1048576.0,
                stated / 1048576.0);
    EXPECT_NEAR(measured / stated, 1.0, 0.25);
}

// --emission-scale (what luz view's P prints for its light sliders): the linear radiosity equation
// makes the image scale exactly with the only emitter's L_e; a material that does not emit is a
// bad argument.
TEST(Cli, EmissionScaleScalesTheImage) {
    const auto dir = test::scratchDir("cli_emission_scale");
    const std::string scene = test::scenePath("cornell_box.gltf").string() + kFast + " --device cpu";
    ASSERT_EQ(runLuz("render " + scene + " -o " + (dir / "one.exr").string()).exitCode, 0);
    const auto r = runLuz("render " + scene + " --emission-scale light=2.5 -o " + (dir / "scaled.exr").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const ImageRGB a = readExr(dir / "one.exr"), b = readExr(dir / "scaled.exr");
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    double worst = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i)
        worst = std::max(worst, std::abs(double(b.rgb[i]) - 2.5 * a.rgb[i]) / (1e-6 + 2.5 * std::abs(a.rgb[i])));
    EXPECT_LT(worst, 1e-4);  // float rounding of the same solve, scaled
    const auto bad = runLuz("render " + scene + " --emission-scale white=2 -o " + (dir / "bad.exr").string());
    EXPECT_EQ(bad.exitCode, 2) << bad.output;
    EXPECT_NE(bad.output.find("'white' is not an emissive material"), std::string::npos) << bad.output;
    EXPECT_EQ(runLuz("render " + scene + " --emission-scale light -o " + (dir / "bad.exr").string()).exitCode, 2);
}

TEST(Cli, OutputIntoAMissingDirectoryFailsBeforeWork) {
    const auto dir = test::scratchDir("cli_missing_dir");
    const auto r = runLuz("render -o " + (dir / "no/such/dir/x.exr").string() + kFast);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("patches"), std::string::npos) << "work started: " << r.output;
}

TEST(Cli, RenderWritesExrPngAndStats) {
    const auto dir = test::scratchDir("cli_render");
    const auto r = runLuz("render " + test::scenePath("cornell_box.gltf").string() + " -o " + (dir / "c.exr").string() +
                          " --stats " + (dir / "s.json").string() + kFast);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(r.output.empty()) << "--quiet printed: " << r.output;
    ASSERT_TRUE(std::filesystem::exists(dir / "c.png"));
    const ImageRGB image = readExr(dir / "c.exr");
    EXPECT_EQ(image.width, 48u);
    EXPECT_EQ(image.height, 48u);
    std::ifstream in(dir / "s.json");
    const auto stats = nlohmann::json::parse(in);
    for (const char* key : {"patches", "hemicube", "solver", "device", "iterations", "residual", "unshot_fraction", "load",
                            "form_factors", "solve", "reflections", "render", "total"})
        EXPECT_TRUE(stats.contains(key)) << key;
    EXPECT_EQ(stats["hemicube"], 16);
    EXPECT_EQ(stats["solver"], "progressive");
    EXPECT_LE(stats["patches"].get<int>(), 120);
    EXPECT_LT(stats["unshot_fraction"].get<double>(), 1e-3);
    EXPECT_TRUE(stats["validation"].get<bool>());  // tests always run luz with the layer on
    EXPECT_EQ(stats["validation_errors"], 0);
}

// Patches and elements with adaptive subdivision (--subdivide-threshold, --min-element-size):
// the stats count the elements, and the image's mean radiance stays within 3 % of the uniform
// mesh's (the same patches shoot the same light; only where it lands is finer). Bad values exit 2.
TEST(Cli, AdaptiveSubdivisionFromTheCommandLine) {
    EXPECT_EQ(runLuz("render --subdivide-threshold -1").exitCode, 2);
    EXPECT_EQ(runLuz("render --subdivide-threshold abc").exitCode, 2);
    EXPECT_EQ(runLuz("render --min-element-size 0").exitCode, 2);
    const auto dir = test::scratchDir("cli_adaptive");
    const std::string scene = test::scenePath("cornell_box.gltf").string();
    auto mean = [](const ImageRGB& image) {
        double sum = 0.0;
        for (float v : image.rgb) sum += v;
        return sum / double(image.rgb.size());
    };
    const auto u = runLuz("render " + scene + " --device cpu -o " + (dir / "u.exr").string() + kFast);
    ASSERT_EQ(u.exitCode, 0) << u.output;
    double progressiveMean[2] = {0.0, 0.0};  // CPU, device
    for (const char* device : {"cpu", "gpu"}) {
        const auto r = runLuz("render " + scene + " --device " + device + " --subdivide-threshold 0.05 -o " +
                              (dir / "a.exr").string() + " --stats " + (dir / "a.json").string() + kFast);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        std::ifstream in(dir / "a.json");
        const auto stats = nlohmann::json::parse(in);
        EXPECT_GT(stats["elements"].get<int>(), stats["patches"].get<int>()) << device;
        EXPECT_GT(stats["subdivision_passes"].get<int>(), 0) << device;
        EXPECT_LT(stats["unshot_fraction"].get<double>(), 1e-3);
        // The splits re-gather the main shooters' light by rays: the image mean within 2 % of the
        // uniform mesh's (measured 1.3 % darker, CPU and device; 3.2 % before shots conserved
        // energy, when the uniform mesh's shots over-delivered).
        const double a = mean(readExr(dir / "a.exr")), b = mean(readExr(dir / "u.exr"));
        EXPECT_NEAR(a, b, 0.02 * b) << device;
        progressiveMean[std::string(device) == "gpu"] = a;
    }
    // The gathering solvers with a patches x elements matrix (radiosity/elements/element_gathering.h):
    // Gauss-Seidel on the CPU, Jacobi's sweeps on the device.
    for (const char* run : {"--device cpu --solver gauss-seidel", "--device gpu --solver jacobi"}) {
        const auto r = runLuz("render " + scene + " " + run + " --subdivide-threshold 0.05 -o " +
                              (dir / "g.exr").string() + " --stats " + (dir / "g.json").string() + kFast);
        ASSERT_EQ(r.exitCode, 0) << run << ": " << r.output;
        std::ifstream in(dir / "g.json");
        const auto stats = nlohmann::json::parse(in);
        EXPECT_GT(stats["elements"].get<int>(), stats["patches"].get<int>()) << run;
        EXPECT_GT(stats["subdivision_passes"].get<int>(), 0) << run;
        EXPECT_TRUE(stats["converged"].get<bool>()) << run;
        const double a = mean(readExr(dir / "g.exr")), b = mean(readExr(dir / "u.exr"));
        EXPECT_NEAR(a, b, 0.03 * b) << run;
        // Progressive over the same kind of elements and the gathering solvers: two discretisations
        // of the light the elements receive, within 2 % (measured 0.5 % on the CPU; 6 % before
        // shots conserved energy).
        const double p = progressiveMean[std::string(run).find("gpu") != std::string::npos];
        EXPECT_NEAR(p, a, 0.02 * a) << run;
    }
    // Textured patches as elements (the lightmap path of the raster pass).
    const auto t = runLuz("render " + test::dataPath("wild/checker_floor.gltf").string() +
                          " --device cpu --subdivide-threshold 0.02 -o " + (dir / "t.exr").string() + kFast);
    EXPECT_EQ(t.exitCode, 0) << t.output;
}

// The preset's hemicube grows with the mesh (cli/options.h, hemicubeForPatches: a patch smaller
// than a cell is aliased); one given by --hemicube is kept. Draft's 64 for 3 000 patches: 160.
TEST(Cli, ThePresetsHemicubeGrowsWithTheMeshAndAGivenOneIsKept) {
    const auto dir = test::scratchDir("cli_hemicube_fit");
    const std::string base = "render " + test::scenePath("cornell_box.gltf").string() +
                             " --quality draft --max-patches 3000 --direct patch --device cpu --width 32 --height 32 --quiet";
    for (const std::string given : {"", " --hemicube 64"}) {
        const auto r = runLuz(base + given + " -o " + (dir / "a.exr").string() + " --stats " + (dir / "a.json").string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        std::ifstream in(dir / "a.json");
        const auto stats = nlohmann::json::parse(in);
        const size_t patches = stats["patches"].get<size_t>();
        ASSERT_GT(patches, 2500u);
        EXPECT_EQ(stats["hemicube"].get<uint32_t>(), given.empty() ? hemicubeForPatches(64, patches) : 64u) << given;
        if (given.empty()) EXPECT_GT(stats["hemicube"].get<uint32_t>(), 64u);
    }
}

TEST(Cli, EverySolverRunsFromTheCommandLine) {
    const auto dir = test::scratchDir("cli_solvers");
    for (const char* solver : {"jacobi", "gauss-seidel", "direct", "progressive"}) {
        const auto r = runLuz("render -o " + (dir / (std::string(solver) + ".exr")).string() + " --solver " + solver +
                              " --stats " + (dir / "s.json").string() + kFast);
        ASSERT_EQ(r.exitCode, 0) << solver << ": " << r.output;
        std::ifstream in(dir / "s.json");
        const auto stats = nlohmann::json::parse(in);
        EXPECT_EQ(stats["solver"], solver);
        EXPECT_TRUE(stats["converged"].get<bool>()) << solver;
    }
}

std::string fileBytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

// The same scene and options give byte-identical EXR files on two runs and with 1 or 2 CPU threads
// (and lavapipe threads), on the CPU path and on the Vulkan device: the GPU sums are fixed point
// or in a fixed order, so no float atomics decide the result.
TEST(Cli, OutputIsDeterministic) {
    const auto dir = test::scratchDir("cli_determinism");
    for (const char* config : {"--device cpu --solver progressive", "--device cpu --solver jacobi",
                               "--device gpu --solver progressive", "--device gpu --solver jacobi"}) {
        std::string first;
        int run = 0;
        for (const char* threads : {"1", "2", "2"}) {
            const auto out = dir / ("run" + std::to_string(run++) + ".exr");
            const auto r = runLuz(std::string("render ") + config + " -o " + out.string() + kFast, 300,
                                  std::string("LUZ_THREADS=") + threads + " LP_NUM_THREADS=" + threads);
            ASSERT_EQ(r.exitCode, 0) << r.output;
            const std::string bytes = fileBytes(out);
            ASSERT_FALSE(bytes.empty());
            if (first.empty()) first = bytes;
            else EXPECT_EQ(bytes, first) << config << " with " << threads << " threads differs";
        }
    }
}

// --reflections auto: the ray pass runs where a material is specular and costs nothing elsewhere.
TEST(Cli, RayPassRunsOnlyWhereTheSceneNeedsIt) {
    const auto dir = test::scratchDir("cli_ray_pass");
    for (const char* name : {"mirror_glass.gltf", "cornell_box.gltf"}) {
        const auto out = dir / (std::string(name) + ".exr");
        const auto r = runLuz("render " + test::scenePath(name).string() + " -o " + out.string() + " --stats " +
                              (dir / "s.json").string() + kFast);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        std::ifstream in(dir / "s.json");
        const auto stats = nlohmann::json::parse(in);
        const bool specular = std::string(name) == "mirror_glass.gltf";
        EXPECT_EQ(stats["reflection_pixels"].get<int>() > 0, specular) << name;
        if (!specular) EXPECT_EQ(stats["rays"], 0);
        const ImageRGB image = readExr(out);
        for (float v : image.rgb) ASSERT_TRUE(std::isfinite(v)) << name;
    }
}

// Bounded waits: a stage that exceeds the fence timeout says which and exits 1, leaving nothing.
TEST(Cli, AStageThatOverrunsItsTimeoutSaysWhichAndExitsOne) {
    const auto dir = test::scratchDir("cli_timeout");
    // 496 hemicubes at N 64 take far longer than 1 ms on any device; on a loaded machine even the upload
    // before them may overrun, so the message must name a stage of this path, not one fixed stage.
    const auto r = runLuz("render --device gpu --solver jacobi --quality draft --width 32 -o " + (dir / "x.exr").string(),
                          120, "LUZ_FENCE_TIMEOUT_MS=1");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    const std::regex named("luz: (upload|readback|hemicube form factors|form factor row sums|jacobi): "
                           "GPU work did not finish within 1 ms on \\S");
    EXPECT_TRUE(std::regex_search(r.output, named)) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
    EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, UnknownCameraIsABadArgument) {
    const auto dir = test::scratchDir("cli_camera");
    const auto r = runLuz("render -o " + (dir / "x.exr").string() + " --camera nosuch" + kFast);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("nosuch"), std::string::npos);
}

}  // namespace
}  // namespace luz
