// luz view in a real window under Xvfb (xvfb-run), on lavapipe with validation on: the solve runs
// to convergence in the window and the screenshot matches `luz render` of the same camera; the
// printed camera reproduces the view in luz render; a scripted resize mid-run recreates the
// swapchain with no validation error; with punctual lights the reflections show render's highlights;
// no display is a clear error; keys pressed at a running view (XTest) screenshot, print and quit. Each test needs xvfb-run, Xvfb and xauth (setup.sh installs xvfb and
// xauth); where one is missing it says which, and fails in CI (CI=true) or, on a developer machine,
// skips (or uses the X server of DISPLAY when one is set).
// Most compare the radiosity image (`--direct patch` on both sides); the --direct pixel tests
// compare the window's accumulated per-pixel direct light with luz render's default image.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>
#include <tuple>

#include <nlohmann/json.hpp>

#include "render/output/exr_io.h"
#include "support/test_support.h"

namespace luz {
namespace {

// Draft quality converges in a few seconds of frames; the comparison does not depend on it.
const std::string kScene = test::scenePath("cornell_box.gltf").string();
const std::string kDraft = " --quality draft --device cpu --width 160 --height 120 --quiet";

bool haveProgram(const char* name) { return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0; }

// How this machine can show a window: "xvfb-run ..." or "" (an X server already there), or why not.
struct Display {
    bool ok = false;
    std::string prefix, why;
};

Display findDisplay() {
    std::string missing;
    for (const char* tool : {"xvfb-run", "Xvfb", "xauth"})
        if (!haveProgram(tool)) missing += std::string(missing.empty() ? "" : ", ") + tool;
    if (missing.empty()) return {true, "xvfb-run -a -s '-screen 0 1024x768x24' ", ""};
    const std::string why = "no X server can be started here: " + missing +
                            " missing (Debian packages xvfb, xauth; setup.sh installs them)";
    // CI must run the tests as they are meant to run, under Xvfb.
    if (test::inCi()) return {false, "", why};
    if (const char* d = std::getenv("DISPLAY"); d && *d) return {true, "", ""};
    return {false, "", why + " and DISPLAY is not set"};
}

test::RunResult runCommand(const std::string& command) {
    test::RunResult result;
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return result;
    std::array<char, 4096> buffer{};
    for (size_t n; (n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) result.output.append(buffer.data(), n);
    const int status = pclose(pipe);
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

test::RunResult runView(const Display& display, const std::string& args) {
    return runCommand(display.prefix + "timeout 240 " + LUZ_BINARY + " view " + args);
}

// Mean absolute difference over every channel, relative to the reference's mean.
double relativeMeanAbsoluteDifference(const ImageRGB& image, const ImageRGB& reference) {
    double diff = 0.0, sum = 0.0;
    for (size_t i = 0; i < reference.rgb.size(); ++i) {
        diff += std::abs(double(image.rgb[i]) - double(reference.rgb[i]));
        sum += std::abs(double(reference.rgb[i]));
    }
    return sum > 0.0 ? diff / sum : diff;
}

nlohmann::json readJson(const std::filesystem::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

// The live solve and the window's raster are the same code as `luz render --device cpu` (the
// ProgressiveStepper and the Gouraud shaders), so the images differ only by float rounding in
// the vertex radiosities; 0.2 % of the mean radiance is far above that and far below any visible
// change (a solve stopped one shot early moves this Cornell image by about 1 %).
constexpr double kImageBound = 2e-3;

TEST(ViewWindow, ConvergedScreenshotMatchesRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Converged");
    const auto shot = dir / "view.png";
    const auto r = runView(display, "--direct patch " + kScene + kDraft + " --validation --no-vsync --slice-ms 40 --frames 3 --converge --screenshot " +
                                        shot.string() + " --stats " + (dir / "view.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    const auto stats = readJson(dir / "view.json");
    EXPECT_TRUE(stats["converged"].get<bool>()) << stats.dump();
    EXPECT_LT(stats["unshot_fraction"].get<double>(), 1e-3);
    EXPECT_EQ(stats["form_factor_rows_remade"].get<int>(), 0);
    EXPECT_EQ(stats["validation_errors"].get<int>(), 0);
    ASSERT_TRUE(std::filesystem::exists(shot));

    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render --direct patch " + kScene + kDraft + " -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr")), b = readExr(reference);
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    const double mad = relativeMeanAbsoluteDifference(a, b);
    std::printf("view screenshot vs luz render: mean |difference| / mean = %.3g\n", mad);
    EXPECT_LT(mad, kImageBound);
}

// --subdivide-threshold in luz view: the element solution is luz render's (same solve, same
// display mesh: kImageBound), and --wireframe draws lines over it (at least 1 % of the pixels).
// That the lines are the elements' outlines is ViewWireframe.ElementOutlinesAreFinerThanPatches.
TEST(ViewWindow, ElementsScreenshotMatchesRenderAndShowsTheElementWireframe) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Elements");
    const std::string elements = " --subdivide-threshold 0.05";
    auto shot = [&](const std::string& name, const std::string& args) {
        const auto path = dir / (name + ".png");
        const auto r = runView(display, "--direct patch " + kScene + kDraft + args + " --validation --no-vsync --frames 2 --converge --screenshot " +
                                            path.string());
        EXPECT_EQ(r.exitCode, 0) << r.output;
        EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
        return readExr(std::filesystem::path(path).replace_extension(".exr"));
    };
    const ImageRGB plain = shot("elements", elements), wired = shot("elements_wire", elements + " --wireframe");
    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render --direct patch " + kScene + kDraft + elements + " --device cpu -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const ImageRGB b = readExr(reference);
    ASSERT_EQ(plain.width, b.width);
    EXPECT_LT(relativeMeanAbsoluteDifference(plain, b), kImageBound);
    size_t lines = 0;
    for (size_t i = 0; i + 2 < plain.rgb.size(); i += 3)
        lines += std::abs(wired.rgb[i] - plain.rgb[i]) + std::abs(wired.rgb[i + 1] - plain.rgb[i + 1]) >
                 1e-4f * (1.0f + std::abs(plain.rgb[i]));
    EXPECT_GT(lines, plain.rgb.size() / 3 / 100);
}

// luz view --subdivide-threshold solves in slices: the first frame is presented before any of the
// solve (one element per patch: the patches' count), later frames while it runs, the splits reach
// the window (more elements at the end), and with --converge the final screenshot is still luz
// render --device cpu's (kImageBound). No timing is asserted: the first frame does no solve work
// by construction, so frames_before_solve_done >= 1 on any machine.
TEST(ViewWindow, ElementsShowFromTheFirstFrameAndConvergeToRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_ElementSlices");
    const std::string elements = " --subdivide-threshold 0.05";
    const auto shot = dir / "view.png";
    const auto r = runView(display, "--direct patch " + kScene + kDraft + elements + " --validation --no-vsync --slice-ms 2 --frames 2 --converge --screenshot " +
                                        shot.string() + " --stats " + (dir / "view.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    const auto stats = readJson(dir / "view.json");
    std::printf("%s\n", stats.dump().c_str());
    EXPECT_TRUE(stats["converged"].get<bool>()) << stats.dump();
    EXPECT_GE(stats["frames_before_solve_done"].get<int>(), 1) << stats.dump();
    EXPECT_GT(stats["solve_done_frame"].get<int>(), 1) << stats.dump();
    EXPECT_GT(stats["elements"].get<int>(), stats["first_frame_elements"].get<int>()) << stats.dump();
    EXPECT_EQ(stats["validation_errors"].get<int>(), 0);
    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render --direct patch " + kScene + kDraft + elements + " --device cpu -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr")), b = readExr(reference);
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    const double mad = relativeMeanAbsoluteDifference(a, b);
    std::printf("sliced element view vs luz render: mean |difference| / mean = %.3g\n", mad);
    EXPECT_LT(mad, kImageBound);
}

TEST(ViewWindow, PrintedCameraReproducesTheViewInRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_PrintedCamera");
    const auto shot = dir / "view.png";
    const auto r = runView(display, kScene + kDraft + " --no-vsync --slice-ms 40 --eye 0.45,0.35,-0.35 --look-at 0.25,0.2,0.3 "
                                    "--frames 2 --converge --print-camera --screenshot " + shot.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const size_t at = r.output.find("luz render ");
    ASSERT_NE(at, std::string::npos) << r.output;
    std::string line = r.output.substr(at + 11, r.output.find('\n', at) - at - 11);
    // What the issue found missing from the line: the device and the exposure (the PNG's).
    EXPECT_NE(line.find("--device cpu"), std::string::npos) << line;
    EXPECT_NE(line.find("--exposure "), std::string::npos) << line;
    const auto reference = dir / "render.exr";
    // The printed line alone: the mesh, solve and passes come with it (nothing added here).
    const auto rr = test::runLuz("render " + line + " --quiet -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << line << "\n" << rr.output;
    const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr")), b = readExr(reference);
    ASSERT_EQ(a.width, b.width) << line;
    ASSERT_EQ(a.height, b.height) << line;
    const double mad = relativeMeanAbsoluteDifference(a, b);
    std::printf("view at a printed camera vs luz render: mean |difference| / mean = %.3g\n", mad);
    EXPECT_LT(mad, kImageBound) << line;
}

// The reflection pass in the window is luz render's: the Gouraud pass's visibility buffer, then the
// ray trees on the device (--device gpu) or the CPU twin (--device cpu). Against luz render's CPU twin
// the CPU path is the same arithmetic (bound as above); the GPU tracer agrees with the CPU one to
// float rounding of the same ray trees, 1 % of the mean is far above what it measures.
TEST(ViewWindow, ReflectionPassMatchesRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Reflections");
    const std::string scene = test::scenePath("mirror_glass.gltf").string();
    const std::string args = " --quality draft --width 96 --height 72 --quiet --reflections on";
    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render --direct patch " + scene + args + " --device cpu -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const ImageRGB b = readExr(reference);
    for (const std::string device : {"cpu", "gpu"}) {
        const auto shot = dir / (device + ".png");
        const auto r = runView(display, "--direct patch " + scene + args + " --device " + device +
                                            " --validation --no-vsync --slice-ms 250 --frames 2 --converge --screenshot " +
                                            shot.string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr"));
        ASSERT_EQ(a.width, b.width);
        const double mad = relativeMeanAbsoluteDifference(a, b);
        std::printf("view (ray pass on %s) vs luz render (CPU twin): mean |difference| / mean = %.3g\n", device.c_str(), mad);
        EXPECT_LT(mad, device == "cpu" ? kImageBound : 1e-2) << device;
    }
}

// The device ray pass traces one pixel of every stride x stride block per frame (its budget) and
// fills the others from their block while the view moves; a screenshot first traces every tree
// of the view, so with a forced stride of 3 and only 2 frames (at most 2 of the 9 cells traced)
// the screenshot still shows luz render's ray trees. The same bound as the GPU row above: the
// same trees to float rounding; a block-filled image differs at every mirror edge, far above it.
TEST(ViewWindow, InterleavedReflectionPassScreenshotMatchesRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_InterleavedReflections");
    const std::string scene = test::scenePath("mirror_glass.gltf").string();
    const std::string args = " --quality draft --width 96 --height 72 --quiet --reflections on";
    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render " + scene + args + " --direct patch --device cpu -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const auto shot = dir / "view.png";
    const auto r = runView(display, "--direct patch " + scene + args + " --device gpu --ray-stride 3 --validation --no-vsync --slice-ms 250 "
                                                   "--frames 2 --converge --screenshot " + shot.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr"));
    const ImageRGB b = readExr(reference);
    ASSERT_EQ(a.width, b.width);
    const double mad = relativeMeanAbsoluteDifference(a, b);
    std::printf("view (GPU ray pass, stride 3) vs luz render (CPU twin): mean |difference| / mean = %.3g\n", mad);
    EXPECT_LT(mad, 1e-2);
}

// --direct pixel, the window's default (issue 18 item 3): once the solve is done, the frames at
// rest trace every pixel's tree with its direct light by shadow rays, on the CPU twin and on the
// device, until the window shows luz render's default image; with the light sliders' scale (the
// emitters the shadow rays sample are scaled too) and with elements (their solution without its
// direct part). --stats' direct_progress says the frames did it (1 at exit, before the screenshot
// completes anything); the image is render's to float rounding (the same seeds, first hits and
// solve: measured 0 and 4e-11 relative difference), bound as the patch image above, while the
// --direct patch image differs from it by 2.5 % of the mean (this metric).
// luz render's image of `scene` + kDraft + `both` + `renderOnly`, and the converged window's
// screenshot after `frames` frames with `both` + `viewOnly`, with its --stats (validation on and
// clean): the cases of the two accumulation tests below.
struct WindowCase {
    ImageRGB view, render;
    nlohmann::json stats;
};

WindowCase windowAgainstRender(const Display& display, const std::filesystem::path& dir, const std::string& name,
                               const std::string& scene, const std::string& both, const std::string& viewOnly,
                               const std::string& renderOnly, int frames) {
    WindowCase out;
    const auto reference = dir / (name + "_render.exr");
    const auto rr = test::runLuz("render " + scene + kDraft + both + renderOnly + " -o " + reference.string());
    EXPECT_EQ(rr.exitCode, 0) << name << ": " << rr.output;
    const auto shot = dir / (name + ".png");
    const auto json = dir / (name + ".json");
    const auto r = runView(display, scene + kDraft + both + " --frames " + std::to_string(frames) + viewOnly +
                                        " --validation --no-vsync --slice-ms 40 --converge --screenshot " + shot.string() +
                                        " --stats " + json.string());
    EXPECT_EQ(r.exitCode, 0) << name << ": " << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    if (rr.exitCode != 0 || r.exitCode != 0) return out;
    out.render = readExr(reference);
    out.view = readExr(std::filesystem::path(shot).replace_extension(".exr"));
    out.stats = readJson(json);
    return out;
}

TEST(ViewWindow, DirectPixelAccumulatesToRendersImageOnBothRayPasses) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_DirectPixel");
    const auto patchReference = dir / "patch.exr";
    ASSERT_EQ(test::runLuz("render --direct patch " + kScene + kDraft + " -o " + patchReference.string()).exitCode, 0);
    // name, scene, options of both (after kDraft's), options of the window only. --ray-stride 1 traces
    // every pending tree in each frame at rest (no budget), so the first such frame completes the
    // view whatever the machine's speed (no test may time anything). Besides the Cornell box: an
    // unlit scene under the sky (the sky's direct light by visibility rays) and a textured floor
    // seen directly and in a mirror.
    const std::string sky = test::dataPath("wild/unlit_box_on_floor.gltf").string();
    const std::string checker = test::dataPath("wild/checker_mirror.gltf").string();
    const std::vector<std::tuple<std::string, std::string, std::string, std::string>> cases = {
        {"cpu", kScene, " --device cpu", " --ray-stride 1"}, {"gpu", kScene, " --device gpu", " --ray-stride 1"},
        {"scaled", kScene, " --device cpu --emission-scale light=2.5", " --ray-stride 1"},
        {"elements", kScene, " --device cpu --subdivide-threshold 0.05", " --ray-stride 1"},
        {"sky", sky, " --sky 0.75 --device cpu", " --ray-stride 1"},
        {"sky-gpu", sky, " --sky 0.75 --device gpu", " --ray-stride 1"},
        {"textured", checker, " --device cpu", " --ray-stride 1"},
        // A fixed stride of 4: the device pass traces one of 16 cells of every block a frame, so
        // after 6 frames at most 6 / 16 of the view is traced (the screenshot completes the rest).
        {"stride", kScene, " --device gpu", " --ray-stride 4 --frames 6"}};
    const auto unrefined = dir / "unrefined.exr";
    ASSERT_EQ(test::runLuz("render --device cpu --refine-spp 0 " + kScene + kDraft + " -o " + unrefined.string()).exitCode, 0);
    for (const auto& [name, scene, extra, viewOnly] : cases) {
        // The presets' --spp 4 and --refine-spp 32: once the four samples are summed, the frames
        // sample the disagreeing pixels again (view/still/still_refinement.h; all in one frame at
        // --ray-stride 1), and the window shows render's default image.
        const WindowCase w = windowAgainstRender(display, dir, name, scene, extra, viewOnly, "", 12);
        ASSERT_GT(w.view.width, 0u) << name;
        const ImageRGB& a = w.view;
        const ImageRGB& b = w.render;
        const nlohmann::json& stats = w.stats;
        EXPECT_EQ(stats["direct"], "pixel") << stats.dump();
        const double progress = stats["direct_progress"].get<double>();
        if (name == "stride") EXPECT_TRUE(progress > 0.0 && progress <= 6.0 / 16.0 + 1e-9) << stats.dump();
        else EXPECT_EQ(progress, 1.0) << name << ": " << stats.dump();
        if (name != "stride") {  // the frames refined the view before the screenshot
            EXPECT_EQ(stats["refine_progress"].get<double>(), 1.0) << name << ": " << stats.dump();
            EXPECT_GT(stats["refined_pixels"].get<size_t>(), 0u) << name << ": " << stats.dump();
        }
        ASSERT_EQ(a.width, b.width);
        const double mad = relativeMeanAbsoluteDifference(a, b);
        std::printf("view --direct pixel (%s) vs luz render: mean |difference| / mean = %.3g\n", name.c_str(), mad);
        EXPECT_LT(mad, kImageBound) << name;
        if (name == "cpu") {  // the test tells the images apart
            const double patchDifference = relativeMeanAbsoluteDifference(readExr(patchReference), b);
            const double refineDifference = relativeMeanAbsoluteDifference(readExr(unrefined), b);
            std::printf("  --direct patch vs --direct pixel: %.3g; --refine-spp 0 vs 32: %.3g\n", patchDifference,
                        refineDifference);
            EXPECT_GT(patchDifference, 10 * kImageBound);
            EXPECT_GT(refineDifference, 2 * kImageBound);
        }
    }
}

// --spp N in the window (issue 18 item 4): while the camera rests, each whole subpixel sample of
// the view goes into a sum and the next is drawn and traced, until all N are summed; the window's
// image is then luz render's --spp N image (the same samples, seeds and order of addition). With
// --ray-stride 1 the frames do it all (samples_summed N at exit, so the screenshot is the frames'
// sum read back); with a stride of 4 and 6 frames they cannot, and the screenshot adds the samples
// still missing by render's own loop. Both ray passes, the plain scene pass (--direct patch, no
// reflections: raster samples only), a textured floor seen in a mirror, and a window resized
// halfway (the sum of the old size dropped, the new size's summed again in the 8 frames left).
TEST(ViewWindow, StillViewSumsSubpixelSamplesToRendersImage) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Spp");
    const std::string checker = test::dataPath("wild/checker_mirror.gltf").string();
    // name, scene, options of both (after kDraft's), of the window only, of render only, samples
    // summed at exit.
    const std::vector<std::tuple<std::string, std::string, std::string, std::string, std::string, int>> cases = {
        {"cpu", kScene, " --spp 4 --device cpu", " --ray-stride 1", "", 4},
        {"gpu", kScene, " --spp 4 --device gpu", " --ray-stride 1", "", 4},
        {"plain", kScene, " --spp 4 --direct patch --reflections off", "", "", 4},
        {"textured", checker, " --spp 2 --device cpu", " --ray-stride 1", "", 2},
        {"stride", kScene, " --spp 4 --device gpu", " --ray-stride 4 --frames 6", "", 0},
        {"resized", kScene, " --spp 4 --device cpu", " --ray-stride 1 --resize-to 120x90", " --width 120 --height 90", 4}};
    const auto centre = dir / "centre.exr";
    ASSERT_EQ(test::runLuz("render " + kScene + kDraft + " --spp 1 -o " + centre.string()).exitCode, 0);
    for (const auto& [name, scene, extra, viewOnly, renderOnly, summed] : cases) {
        // --refine-spp 0 on both: the sum alone (the refinement after it: the test above).
        const WindowCase w =
            windowAgainstRender(display, dir, name, scene, extra + " --refine-spp 0", viewOnly, renderOnly, 16);
        ASSERT_GT(w.view.width, 0u) << name;
        const ImageRGB& a = w.view;
        const ImageRGB& b = w.render;
        const nlohmann::json& stats = w.stats;
        EXPECT_EQ(stats["spp"], extra.find("--spp 2") != std::string::npos ? 2 : 4) << stats.dump();
        EXPECT_EQ(stats["samples_summed"].get<int>(), summed) << name << ": " << stats.dump();
        ASSERT_EQ(a.width, b.width) << name;
        ASSERT_EQ(a.height, b.height) << name;
        const double mad = relativeMeanAbsoluteDifference(a, b);
        std::printf("view --spp (%s) vs luz render: mean |difference| / mean = %.3g\n", name.c_str(), mad);
        EXPECT_LT(mad, kImageBound) << name;
        if (name == "cpu") {  // the test tells the antialiased image from the centre-sampled one
            const double centreDifference = relativeMeanAbsoluteDifference(readExr(centre), b);
            std::printf("  --spp 1 vs --spp 4: %.3g\n", centreDifference);
            EXPECT_GT(centreDifference, 5 * kImageBound);
        }
    }
}

// The converged window's screenshot of tests/data/wild/NAME.gltf and luz render's image of it
// (render's options `args` + `renderExtra`), both read back as linear radiance.
struct ViewAndRender {
    ImageRGB view, render;
};

ViewAndRender viewAndRender(const Display& display, const std::filesystem::path& dir, const std::string& name,
                            const std::string& args, const std::string& renderExtra) {
    const std::string scene = test::dataPath("wild/" + name + ".gltf").string();
    const auto reference = dir / (name + ".exr");
    const auto rr = test::runLuz("render --direct patch " + scene + args + renderExtra + " -o " + reference.string());
    EXPECT_EQ(rr.exitCode, 0) << rr.output;
    const auto shot = dir / (name + "_view.png");
    const auto r = runView(display, "--direct patch " + scene + args + " --validation --no-vsync --slice-ms 100 --frames 2 --converge --screenshot " +
                                        shot.string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    if (rr.exitCode != 0 || r.exitCode != 0) return {};
    return {readExr(std::filesystem::path(shot).replace_extension(".exr")), readExr(reference)};
}

// Textured scenes in the window (tests/data/wild, tools/make_wild_scenes.py): the scene pass
// draws luz render's textured Gouraud shaders and the reflection pass its textured hits, so the
// converged screenshot shows the checks as render's image does (same bound as the untextured
// screenshot): the checker floor straight on, and seen in a mirror through the CPU ray pass.
TEST(ViewWindow, TexturedScenesMatchRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Textured");
    for (const std::string name : {"checker_floor", "checker_mirror"}) {
        const std::string args = " --width 64 --height 64 --hemicube 32 --patch-size 0.25 --device cpu --quiet" +
                                 std::string(name == "checker_mirror" ? " --reflections on" : " --reflections off");
        const ViewAndRender images = viewAndRender(display, dir, name, args, "");
        const ImageRGB &a = images.view, &b = images.render;
        ASSERT_GT(a.width, 0u) << name;
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        const double mad = relativeMeanAbsoluteDifference(a, b);
        std::printf("view %s vs luz render: mean |difference| / mean = %.3g\n", name.c_str(), mad);
        EXPECT_LT(mad, kImageBound) << name;
    }
}

// A scene with no light is lit by the sky in the window as in luz render (issue 10 item 5): the
// sky's first shot in the live solve, the sky behind every pixel that sees no surface, and rays
// that leave the scene (the GPU ray pass, against the CPU twin of luz render).
TEST(ViewWindow, SkyLitScenesMatchRender) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Sky");
    for (const std::string name : {"unlit_box_on_floor", "unlit_mirror"}) {
        const std::string args = " --width 64 --height 64 --hemicube 32 --quiet --sky 0.75" +
                                 std::string(name == "unlit_mirror" ? " --reflections on" : " --reflections off");
        const ViewAndRender images = viewAndRender(display, dir, name, args, " --device cpu");
        const ImageRGB &a = images.view, &b = images.render;
        ASSERT_GT(a.width, 0u) << name;
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        // Some pixel sees the sky itself: radiance 0.75 in every channel (1e-5).
        size_t skyPixels = 0;
        for (size_t p = 0; p < size_t(a.width) * a.height; ++p) {
            const glm::vec3 c = a.at(p % a.width, p / a.width);
            skyPixels += std::abs(c.x - 0.75f) < 1e-5f && std::abs(c.y - 0.75f) < 1e-5f && std::abs(c.z - 0.75f) < 1e-5f;
        }
        EXPECT_GT(skyPixels, 0u) << name;
        const double mad = relativeMeanAbsoluteDifference(a, b);
        std::printf("view %s vs luz render: mean |difference| / mean = %.3g, %zu sky pixels\n", name.c_str(), mad, skyPixels);
        EXPECT_LT(mad, kImageBound) << name;
    }
}

float peakValue(const ImageRGB& image) {
    float peak = 0.0f;
    for (float v : image.rgb) peak = std::max(peak, v);
    return peak;
}

// With punctual lights the window's reflections show luz render's highlights (the trace scene
// carries the lights; GPU ray pass, the default). A highlight of the bulb in the back-wall mirror
// (lobe exponent 4998) is the brightest thing in the image, hundreds of times the walls, so the
// peak pixel tells it apart: within 1e-3 of render's (the same tree on GPU and CPU agree to ~1e-7).
TEST(ViewWindow, ReflectionsShowThePointLightsHighlights) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Highlights");
    const std::string scene = test::scenePath("point_lights.gltf").string();
    const std::string args = " --quality draft --width 96 --height 96 --quiet --reflections on";
    const auto reference = dir / "render.exr";
    const auto rr = test::runLuz("render --direct patch " + scene + args + " --device cpu -o " + reference.string());
    ASSERT_EQ(rr.exitCode, 0) << rr.output;
    const ImageRGB b = readExr(reference);
    const auto shot = dir / "gpu.png";
    const auto r = runView(display, "--direct patch " + scene + args + " --validation --no-vsync --slice-ms 250 --frames 2 --converge --screenshot " +
                                        shot.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    const ImageRGB a = readExr(std::filesystem::path(shot).replace_extension(".exr"));
    ASSERT_EQ(a.width, b.width);
    std::vector<float> sorted = b.rgb;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    const float median = sorted[sorted.size() / 2];
    std::printf("point lights: render peak %.4g (median %.4g), view peak %.4g, mean |difference| / mean = %.3g\n",
                peakValue(b), median, peakValue(a), relativeMeanAbsoluteDifference(a, b));
    EXPECT_GT(peakValue(b), 100.0f * median);  // a highlight is in the view
    EXPECT_NEAR(peakValue(a), peakValue(b), 1e-3f * peakValue(b));
    EXPECT_LT(relativeMeanAbsoluteDifference(a, b), 1e-2);
}

TEST(ViewWindow, ScriptedResizeMidRunRecreatesTheSwapchainCleanly) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Resize");
    const auto shot = dir / "resized.png";
    // Resized halfway through 8 frames, while the solve still runs (no --converge).
    const auto r = runView(display, kScene + kDraft + " --validation --no-vsync --frames 8 --resize-to 200x90 --screenshot " +
                                        shot.string() + " --stats " + (dir / "view.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    const auto stats = readJson(dir / "view.json");
    EXPECT_GE(stats["swapchain_recreations"].get<int>(), 1) << stats.dump();
    EXPECT_EQ(stats["validation_errors"].get<int>(), 0);
    const ImageRGB image = readExr(std::filesystem::path(shot).replace_extension(".exr"));
    EXPECT_EQ(image.width, 200u);
    EXPECT_EQ(image.height, 90u);
}

// Key taps as a keyboard makes them (XTest through the X server and GLFW), each pressed and
// released within 1 ms between two polls: the window's key queue sees every one. Polling the key
// state once per frame, as luz view did, saw about one tap in ten at 150 fps.
TEST(ViewWindow, EveryKeyTapReachesTheWindowLayer) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto r = runCommand(display.prefix + "timeout 120 " + LUZ_KEY_PROBE + " 10");
    if (r.exitCode == 77 && !test::inCi()) GTEST_SKIP() << r.output;
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("taps sent 10 seen 10"), std::string::npos) << r.output;
}

// A window the device cannot draw is refused before any work, as luz render refuses its image
// (Cli.AnImageTheDeviceCannotHoldIsRefusedBeforeWork): exit 2 naming the largest size of the aspect
// that fits, nothing meshed. It was VK_ERROR_OUT_OF_DEVICE_MEMORY in vkBindImageMemory after the
// meshing, exit 1. A device that holds 16384 x 16384 twice over runs it (nothing more asserted).
TEST(ViewWindow, AWindowTheDeviceCannotHoldIsRefusedBeforeWork) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    // luz's own exit status, echoed: xvfb-run's can be its clean-up's ("problem while cleaning up
    // temporary directory", 5) when its client exits this quickly.
    const auto r = runCommand(display.prefix + "sh -c '" + LUZ_BINARY + " view " + kScene +
                              " --quality draft --device cpu --width 16384 --height 16384 --frames 1; echo luz exit $?'");
    if (r.output.find("luz exit 0") != std::string::npos) GTEST_SKIP() << "this device holds a 16384 x 16384 window";
    EXPECT_NE(r.output.find("luz exit 2"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the largest image of this aspect that fits is "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find(" patches"), std::string::npos) << "meshed before the check:\n" << r.output;
}

// Keys pressed at a running luz view, through the X server as a keyboard sends them (XTest), act as
// the README's table says: F12 writes luz_view_<scene>_<stamp>.png and .exr into --screenshot-dir,
// P prints the luz render line, Esc quits with exit 0. The whole path: X -> GLFW's key callback ->
// InputState -> view/input/key_actions -> the viewer (the probe above stops at the window layer).
TEST(ViewWindow, KeysAtARunningViewActAsTheReadmeSays) {
    const Display display = findDisplay();
    LUZ_REQUIRE_TOOL(display.ok, display.why);
    const auto dir = test::scratchDir("ViewWindow_Keys");
    const auto shots = dir / "shots";
    std::filesystem::create_directories(shots);
    const auto script = dir / "keys.sh";
    test::writeFile(script, std::string("timeout 200 ") + LUZ_BINARY + " view " + kScene + kDraft +
                                " --no-vsync --screenshot-dir " + shots.string() + " &\n"
                                "view=$!\n"
                                "timeout 150 " + LUZ_KEY_SENDER + " 'luz view: cornell_box.gltf' F12 p Escape\n"
                                "sender=$?\n"
                                "wait $view\n"
                                "echo \"exit codes: view $? sender $sender\"\n");
    const auto r = runCommand(display.prefix + "sh " + script.string());
    if (r.output.find("sender 77") != std::string::npos && !test::inCi()) GTEST_SKIP() << r.output;
    EXPECT_NE(r.output.find("exit codes: view 0 sender 0"), std::string::npos) << r.output;  // Esc quit
    EXPECT_NE(r.output.find("luz render " + kScene), std::string::npos) << r.output;          // P
    std::vector<std::string> written;
    for (const auto& entry : std::filesystem::directory_iterator(shots)) written.push_back(entry.path().filename().string());
    std::sort(written.begin(), written.end());
    ASSERT_EQ(written.size(), 2u) << r.output;  // F12: one PNG and its EXR
    EXPECT_EQ(written[0].rfind("luz_view_cornell_box_2", 0), 0u) << written[0];
    EXPECT_EQ(std::filesystem::path(written[0]).extension(), ".exr");
    EXPECT_EQ(std::filesystem::path(written[1]).extension(), ".png");
    EXPECT_EQ(std::filesystem::path(written[0]).stem(), std::filesystem::path(written[1]).stem());
    const ImageRGB shot = readExr(shots / written[0]);
    EXPECT_EQ(shot.width, 160u);
    EXPECT_EQ(shot.height, 120u);
}

TEST(ViewWindow, NoDisplayOrNoSceneIsAClearError) {
    const auto noDisplay = runCommand(std::string("env -u DISPLAY -u WAYLAND_DISPLAY timeout 60 ") + LUZ_BINARY + " view " +
                                      kScene + kDraft);
    EXPECT_EQ(noDisplay.exitCode, 1) << noDisplay.output;
    EXPECT_NE(noDisplay.output.find("cannot open a window"), std::string::npos) << noDisplay.output;
    const auto noScene = test::runLuz("view /nonexistent/missing.gltf --frames 1");
    EXPECT_EQ(noScene.exitCode, 1) << noScene.output;
    EXPECT_NE(noScene.output.find("missing.gltf"), std::string::npos) << noScene.output;
    EXPECT_EQ(test::runLuz("view --frames 0").exitCode, 2);
    EXPECT_EQ(test::runLuz("view --screenshot out.jpg").exitCode, 2);
    for (const std::string bad : {"0", "x", "100000"}) {  // as luz render's, before the window opens
        const auto spp = test::runLuz("view --spp " + bad + " --frames 1 " + kScene);
        EXPECT_EQ(spp.exitCode, 2) << spp.output;
        EXPECT_NE(spp.output.find("--spp"), std::string::npos) << spp.output;
    }
    // F12's directory is checked before the window opens.
    const auto noDir = test::runLuz("view --screenshot-dir /nonexistent/shots --frames 1 " + kScene + kDraft);
    EXPECT_EQ(noDir.exitCode, 2) << noDir.output;
    EXPECT_NE(noDir.output.find("--screenshot-dir: /nonexistent/shots does not exist"), std::string::npos) << noDir.output;
    EXPECT_EQ(test::runLuz("view --solver direct --frames 1 /nonexistent.gltf").exitCode, 1);
}

}  // namespace
}  // namespace luz
