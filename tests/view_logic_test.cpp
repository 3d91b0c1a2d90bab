// luz view's logic without a window: the fly camera, the camera written as luz render options
// (parsed back it is the same camera and renders the same image), and the live solver (the same
// solution as the batch solvers; emission changes re-solve without new form factors, and the
// result scales exactly with the emission, as the linear radiosity equation says it must).
#include <gtest/gtest.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "cli/camera_choice.h"
#include "cli/emission_scale.h"
#include "cli/options.h"
#include "core/error.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "scene/gltf_loader.h"
#include "scene/texture_pack.h"
#include "support/mirror_box.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "view/input/camera_controller.h"
#include "view/input/input_state.h"
#include "view/input/key_actions.h"
#include "view/window/overlay_panel.h"
#include "view/render_line.h"
#include "view/screenshot_name.h"
#include "radiosity/elements/element_display.h"
#include "view/element_view.h"
#include "view/live_solver.h"
#include "view/scene_pass.h"
#include "vk/context.h"

namespace luz {
namespace {

using view::CameraController;
using view::CameraInput;

Camera cornellCamera() { return loadScene(test::scenePath("cornell_box.gltf")).cameras.at(0); }

TEST(ViewCamera, WalksAtTheSceneScaledSpeed) {
    const Camera start = cornellCamera();
    CameraController c(start, 2.0f);
    EXPECT_FLOAT_EQ(c.speed(), 0.5f);  // a quarter of the scene diagonal per second
    CameraInput in;
    in.held[size_t(view::Motion::forward)] = 0.5;
    ASSERT_TRUE(c.update(in));
    EXPECT_NEAR(glm::length(c.camera().position - start.position), 0.25f, 1e-6f);
    EXPECT_NEAR(glm::dot(c.camera().position - start.position, glm::normalize(start.forward)), 0.25f, 1e-6f);
    in = {};
    in.held[size_t(view::Motion::up)] = 0.25;
    in.fast = true;  // Shift: four times
    const glm::vec3 before = c.camera().position;
    c.update(in);
    EXPECT_NEAR(glm::dot(c.camera().position - before, start.up), 0.5f, 1e-6f);
    EXPECT_FALSE(c.update(CameraInput{}));  // no input, no motion
}

TEST(ViewCamera, MouseLookYawsAboutUpAndClampsPitch) {
    Camera start = cornellCamera();
    CameraController c(start, 1.0f);
    CameraInput in;
    in.lookDx = 100.0;  // right by 100 pixels: yaw by 0.3 rad, to the right
    c.update(in);
    const float angle = std::acos(std::clamp(glm::dot(c.camera().forward, glm::normalize(start.forward)), -1.0f, 1.0f));
    EXPECT_NEAR(angle, 100.0f * CameraController::kRadiansPerPixel, 1e-5f);
    EXPECT_GT(glm::dot(c.camera().forward, glm::cross(start.forward, start.up)), 0.0f);
    EXPECT_NEAR(glm::dot(c.camera().forward, start.up), glm::dot(glm::normalize(start.forward), start.up), 1e-5f);
    in = {};
    in.lookDy = -1e6;  // far up: stops 1 degree short of the up axis
    c.update(in);
    EXPECT_NEAR(std::asin(glm::dot(c.camera().forward, start.up)), glm::radians(89.0f), 1e-4f);
    EXPECT_NEAR(glm::length(c.camera().forward), 1.0f, 1e-6f);
}

RenderOptions parseArguments(const std::string& line) {
    std::vector<std::string> words{"luz", "render"};
    std::istringstream ss(line);
    for (std::string w; ss >> w;) words.push_back(w);
    std::vector<const char*> argv;
    for (const auto& w : words) argv.push_back(w.c_str());
    return parseCommandLine(int(argv.size()), argv.data());
}

using view::InputState;
using view::KeyFrame;
using view::Motion;

// GLFW delivers the events queued since the last poll all at once, at the poll: a 1 ms tap of P is
// a press and a release stamped with the same time. Polled key state sees neither (the key is up
// at the poll); the event queue sees the press, once (issue 21: 1 tap in 10 registered at 150 fps).
TEST(ViewInput, ATapBetweenTwoFramesCountsOnce) {
    InputState input(0.0);
    EXPECT_TRUE(input.take(0.1).presses.empty());
    input.onKey(GLFW_KEY_P, GLFW_PRESS, 0.15);
    input.onKey(GLFW_KEY_P, GLFW_RELEASE, 0.15);
    input.onKey(GLFW_KEY_F12, GLFW_PRESS, 0.16);
    input.onKey(GLFW_KEY_F12, GLFW_REPEAT, 0.17);  // auto-repeat is not another press
    input.onKey(GLFW_KEY_F12, GLFW_RELEASE, 0.18);
    const KeyFrame f = input.take(0.2);
    ASSERT_EQ(f.presses.size(), 2u);
    EXPECT_EQ(f.presses[0], GLFW_KEY_P);
    EXPECT_EQ(f.presses[1], GLFW_KEY_F12);
    EXPECT_FALSE(input.down(GLFW_KEY_P));
    EXPECT_TRUE(input.take(0.3).presses.empty());  // taken once
    // Two taps within one slow frame (7 fps) are two presses.
    for (double t : {0.31, 0.35}) input.onKey(GLFW_KEY_SPACE, GLFW_PRESS, t), input.onKey(GLFW_KEY_SPACE, GLFW_RELEASE, t + 0.01);
    EXPECT_EQ(input.take(0.44).presses.size(), 2u);
}

// Every press acts once on the panel's controls, as the window's frame loop applies it; while Dear
// ImGui has the keyboard (a value being typed) only F1 acts: Tab is ImGui's there, letters are text.
TEST(ViewKeys, EveryPressActsOnceAndOnlyF1WhileTyping) {
    view::PanelControls c;
    EXPECT_TRUE(view::applyKeyPress(GLFW_KEY_ESCAPE, false, 0, c).quit);
    view::applyKeyPress(GLFW_KEY_P, false, 0, c);
    view::applyKeyPress(GLFW_KEY_F12, false, 0, c);
    view::applyKeyPress(GLFW_KEY_R, false, 0, c);
    EXPECT_TRUE(c.printCamera && c.screenshot && c.restart);
    for (int k = 0; k < 3; ++k) view::applyKeyPress(GLFW_KEY_SPACE, false, 0, c);
    EXPECT_TRUE(c.paused);  // three toggles
    view::applyKeyPress(GLFW_KEY_F1, false, 0, c);
    EXPECT_FALSE(c.visible);
    view::applyKeyPress(GLFW_KEY_TAB, false, 0, c);
    EXPECT_TRUE(c.visible);
    EXPECT_EQ(view::applyKeyPress(GLFW_KEY_2, false, 3, c).camera, 1);
    EXPECT_EQ(view::applyKeyPress(GLFW_KEY_4, false, 3, c).camera, -1);  // the scene has 3 cameras
    EXPECT_EQ(view::applyKeyPress(GLFW_KEY_W, false, 3, c).camera, -1);  // a fly key: held time, not a press

    view::PanelControls typed;
    for (int key : {GLFW_KEY_ESCAPE, GLFW_KEY_P, GLFW_KEY_F12, GLFW_KEY_R, GLFW_KEY_SPACE, GLFW_KEY_TAB, GLFW_KEY_1}) {
        const view::KeyEffect e = view::applyKeyPress(key, true, 3, typed);
        EXPECT_FALSE(e.quit);
        EXPECT_EQ(e.camera, -1);
    }
    EXPECT_FALSE(typed.printCamera || typed.screenshot || typed.restart || typed.paused || !typed.visible);
    view::applyKeyPress(GLFW_KEY_F1, true, 3, typed);
    EXPECT_FALSE(typed.visible);
}

// The README's window section lists every key the window acts on, and nothing else: the presses of
// view/input/key_actions and the held keys and mouse drag of InputState and CameraController.
TEST(ViewKeys, TheReadmeTableListsEveryKey) {
    std::ifstream in(std::string(LUZ_SOURCE_DIR) + "/README.md");
    ASSERT_TRUE(in) << "README.md";
    std::string line;
    bool inWindow = false, inKeys = false;
    std::set<std::string> listed;
    while (std::getline(in, line)) {
        if (line.rfind("## ", 0) == 0) inWindow = line.find("luz view") != std::string::npos;
        if (!inWindow) continue;
        if (line.rfind("| key |", 0) == 0) inKeys = true;
        else if (inKeys && line.rfind("| ", 0) == 0) listed.insert(line.substr(2, line.find(" |", 2) - 2));
        else if (inKeys && line.rfind("|-", 0) != 0) inKeys = false;
    }
    std::set<std::string> expected = {"W / S, A / D, E / Q", "Shift (held)", "right mouse button (drag)"};
    for (const view::KeyBinding& b : view::kKeyBindings) expected.insert(b.readmeName);
    EXPECT_EQ(listed, expected);
}

// Holding W for one wall second moves a quarter of the scene diagonal whatever the frame rate: at
// 5 fps and at 150 fps (the events arrive at the polls, as GLFW delivers them). The old loop moved
// min(dt, 0.1) per frame: half the distance at 5 fps.
double metresAfterHoldingW(double fps, double holdSeconds, double diagonal) {
    const Camera start = cornellCamera();
    CameraController camera(start, float(diagonal));
    InputState input(0.0);
    const double frame = 1.0 / fps;
    const int frames = int(std::lround((holdSeconds + 0.5) / frame));
    for (int k = 1; k <= frames; ++k) {
        const double t = k * frame;
        if (k == 1) input.onKey(GLFW_KEY_W, GLFW_PRESS, t);  // seen at the first poll
        if (std::abs(t - (frame + holdSeconds)) < 1e-9) input.onKey(GLFW_KEY_W, GLFW_RELEASE, t);
        const KeyFrame f = input.take(t);
        CameraInput in;
        in.held = f.held;
        in.fast = f.fast;
        camera.update(in);
    }
    return glm::length(camera.camera().position - start.position);
}

TEST(ViewInput, MotionPerWallSecondIsTheSameAt5And150Fps) {
    const double diagonal = 0.98;  // about the Cornell box's: 0.245 m/s
    for (double fps : {5.0, 150.0}) {
        EXPECT_NEAR(metresAfterHoldingW(fps, 1.0, diagonal), 0.25 * diagonal, 1e-5) << fps << " fps";
        EXPECT_NEAR(metresAfterHoldingW(fps, 2.0, diagonal), 0.5 * diagonal, 1e-5) << fps << " fps";
    }
}

// A frame longer than kMaxFrameSeconds (a screenshot written, a hitch) moves as far as that cap, not
// across the room; Shift held during the frame is four times as fast.
TEST(ViewInput, ALongFrameMovesFurtherUpToTheCap) {
    InputState input(0.0);
    input.onKey(GLFW_KEY_D, GLFW_PRESS, 0.0);
    const KeyFrame slow = input.take(0.2);
    EXPECT_NEAR(slow.held[size_t(Motion::right)], 0.2, 1e-12);
    const KeyFrame stall = input.take(3.2);
    EXPECT_NEAR(stall.held[size_t(Motion::right)], InputState::kMaxFrameSeconds, 1e-12);
    input.onKey(GLFW_KEY_LEFT_SHIFT, GLFW_PRESS, 3.25);
    input.onKey(GLFW_KEY_D, GLFW_RELEASE, 3.3);
    const KeyFrame fast = input.take(3.4);
    EXPECT_TRUE(fast.fast);
    EXPECT_NEAR(fast.held[size_t(Motion::right)], 0.1, 1e-12);
    input.releaseAll(3.5);  // focus lost: nothing stays held
    EXPECT_FALSE(input.down(GLFW_KEY_LEFT_SHIFT));
    EXPECT_EQ(input.take(3.6).held[size_t(Motion::right)], 0.0);
}

// The live solve's slice keeps kSolveShare of its and the ray pass's time whatever the ray pass
// costs: with a 140 ms ray pass (mirror_glass at 7 fps) a fixed 8 ms slice was 5 % of the frame.
TEST(ViewSolveShare, TheSliceKeepsItsShareOfTheFrame) {
    for (double rayPassMs : {0.0, 2.0, 20.0, 140.0, 400.0}) {
        const double slice = view::solveSliceMs(8.0, rayPassMs);
        EXPECT_GE(slice, 8.0);
        EXPECT_GE(slice / (slice + rayPassMs), view::kSolveShare - 1e-12) << rayPassMs;
    }
    EXPECT_DOUBLE_EQ(view::solveSliceMs(8.0, 0.0), 8.0);  // no ray pass: --slice-ms, as before
    EXPECT_DOUBLE_EQ(view::solveSliceMs(8.0, 5000.0), view::kMaxSliceMs);  // the window still answers
}

// The overlay's solve time is the current solve's: after R it starts again from 0 (it added up
// over restarts: 0.09, 0.18, 0.26 s), while the form factors made stay counted once.
TEST(LiveSolver, SolveTimeStartsAgainAtARestart) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 150;
    const PatchMesh mesh = meshScene(scene, m);
    view::LiveSolverSettings settings;
    settings.hemicube = 32;
    view::LiveSolver solver(scene, mesh, settings);
    while (!solver.done()) solver.step(std::chrono::milliseconds(50));
    const view::LiveSolverStats first = solver.stats();
    EXPECT_GT(first.solveSeconds, 0.0);
    solver.restart();
    EXPECT_EQ(solver.stats().solveSeconds, 0.0);
    EXPECT_EQ(solver.stats().formFactorSeconds, first.formFactorSeconds);
    while (!solver.done()) solver.step(std::chrono::milliseconds(50));
    // The second solve reuses every row, so it costs no more than the first (which made them).
    EXPECT_LE(solver.stats().solveSeconds, first.solveSeconds + first.formFactorSeconds);
}

// The panel in a headless Dear ImGui context (no backend), as the window builds it each frame.
struct HeadlessImGui {
    HeadlessImGui(float width, float height) {
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr;
        io.DisplaySize = ImVec2(width, height);
        io.DeltaTime = 1.0f / 60.0f;
        unsigned char* pixels = nullptr;
        int w = 0, h = 0;
        io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
    }
    ~HeadlessImGui() { ImGui::DestroyContext(); }
    ImGuiWindow* frame(const view::PanelInfo& info, view::PanelControls& controls) {
        ImGui::NewFrame();
        view::buildPanel(info, controls);
        ImGui::Render();
        return ImGui::FindWindowByName("luz view (F1 hides)");
    }
};

view::PanelInfo mirrorGlassInfo() {
    view::PanelInfo info;
    info.solve.solver = "progressive";
    info.solve.measureName = "unshot fraction";
    info.solve.patches = 2000;
    info.emitterNames = {"light"};
    info.stageMs = {{"solve slice (CPU)", 8.0}, {"CPU ray pass (wall)", 140.0}, {"tone map + overlay (GPU)", 3.0}};
    info.device = "llvmpipe (LLVM 15.0.6, 256 bits)";
    info.screenshotDir = ".";
    return info;
}

// By default the panel covers a small corner of the 512 x 512 view (it hid mirror_glass's mirror and
// sphere), F1/Tab hide it, and after the window was made tiny and large again its title bar is on
// screen.
TEST(ViewPanel, SmallByDefaultHideableAndItsTitleBarStaysOnScreen) {
    HeadlessImGui gui(512, 512);
    const view::PanelInfo info = mirrorGlassInfo();
    view::PanelControls controls;
    controls.emissionScale = {1.0f};
    ImGuiWindow* w = nullptr;
    for (int k = 0; k < 3; ++k) w = gui.frame(info, controls);  // auto-resize settles
    ASSERT_NE(w, nullptr);
    const double area = double(w->Size.x) * w->Size.y / (512.0 * 512.0);
    std::printf("panel %.0f x %.0f: %.1f %% of the view\n", w->Size.x, w->Size.y, 100.0 * area);
    EXPECT_LT(area, 0.12);
    EXPECT_LT(w->Size.x, 0.6f * 512.0f);

    ImGui::GetIO().DisplaySize = ImVec2(40, 30);  // made tiny...
    for (int k = 0; k < 3; ++k) w = gui.frame(info, controls);
    ImGui::SetWindowPos("luz view (F1 hides)", ImVec2(-300, -200));  // ...and the panel left off it
    ImGui::GetIO().DisplaySize = ImVec2(640, 480);  // ...and large again
    for (int k = 0; k < 2; ++k) w = gui.frame(info, controls);
    EXPECT_GE(w->Pos.x, 0.0f);
    EXPECT_GE(w->Pos.y, 0.0f);
    EXPECT_LE(w->Pos.y + ImGui::GetFrameHeight(), 480.0f);

    controls.visible = false;  // F1
    w = gui.frame(info, controls);
    EXPECT_FALSE(w->Active);
}

// The exposure slider works in stops around the reference: one click anywhere on it changes the
// exposure by at most 2^kExposureStops (one click could set 258 on the old 1e-3..1e3 slider).
TEST(ViewPanel, ExposureStopsStayNearTheReference) {
    view::PanelControls c;
    c.referenceExposure = 0.5f;
    EXPECT_FLOAT_EQ(c.exposure(), 0.5f);
    c.exposureStops = 1.0f;
    EXPECT_FLOAT_EQ(c.exposure(), 1.0f);
    c.exposureStops = 1e6f;
    EXPECT_FLOAT_EQ(c.exposure(), 0.5f * std::exp2(view::kExposureStops));
    EXPECT_LE(view::kExposureStops, 8.0f);
    EXPECT_STREQ(view::rayPassName(true), "GPU ray pass");
    EXPECT_STREQ(view::rayPassName(false), "CPU ray pass");
}

// F12's names: in --screenshot-dir, stamped with the date and time, never one already there.
TEST(ViewScreenshot, NamesAreStampedInTheDirectoryAndNeverCollide) {
    const auto dir = test::scratchDir("ViewScreenshot_Names");
    const auto when = std::chrono::system_clock::now();
    const auto a = view::screenshotPath(dir, "mirror_glass", when);
    EXPECT_EQ(a.parent_path(), dir);
    EXPECT_EQ(a.extension(), ".png");
    EXPECT_EQ(a.filename().string().rfind("luz_view_mirror_glass_2", 0), 0u) << a;  // a year 2xxx stamp
    EXPECT_EQ(view::screenshotPath(dir, "mirror_glass", when), a);  // nothing written yet
    test::writeFile(std::filesystem::path(a).replace_extension(".exr"), "taken");
    const auto b = view::screenshotPath(dir, "mirror_glass", when);  // the same millisecond
    EXPECT_NE(b, a);
    test::writeFile(b, "taken");
    EXPECT_NE(view::screenshotPath(dir, "mirror_glass", when), b);
    EXPECT_NE(view::screenshotPath(dir, "mirror_glass", when + std::chrono::seconds(1)), a);
    EXPECT_THROW(view::checkScreenshotDir(dir / "missing"), UsageError);
    EXPECT_THROW(view::checkScreenshotDir(b), UsageError);  // a file, not a directory
    EXPECT_NO_THROW(view::checkScreenshotDir(dir));
}

// P's line reproduces the view: the light sliders round-trip through --emission-scale, and the up
// vector is printed as the direction it is (0,2.22044605e-16,-1 was printed for 0,0,-1).
TEST(ViewCamera, PrintedLineCarriesTheSlidersAndRoundsTheUpVector) {
    const Scene scene = loadScene(test::scenePath("mirror_glass.gltf"));
    std::vector<float> scale(scene.materials.size(), 1.0f);
    size_t light = 0;
    while (!scene.materials[light].emits()) ++light;
    scale[light] = 2.5f;
    const std::string argument = emissionScaleArgument(scene, scale);
    const RenderOptions parsed = parseArguments(argument.substr(1));
    EXPECT_EQ(emissionScalePerMaterial(scene, parsed.emissionScale), scale) << argument;
    EXPECT_EQ(emissionScaleArgument(scene, std::vector<float>(scene.materials.size(), 1.0f)), "");
    EXPECT_THROW(emissionScalePerMaterial(scene, {{"white", 2.0f}}), UsageError);  // not emissive
    EXPECT_THROW(emissionScalePerMaterial(scene, {{"nosuch", 2.0f}}), UsageError);

    Camera c = cornellCamera();
    c.up = glm::vec3(0.0f, 2.22044605e-16f, -1.0f);
    c.forward = glm::vec3(0.0f, -1.0f, 0.0f);
    c.position = glm::vec3(0.278f, 0.5f, 0.25f);
    const std::string line = cameraArguments(c);
    EXPECT_NE(line.find("--up 0,0,-1"), std::string::npos) << line;
    EXPECT_NE(line.find("--eye 0.278,0.5,0.25"), std::string::npos) << line;
    const Camera back = applyCameraPose(c, parseArguments(line), glm::dvec3(0.0));
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(back.position[k], c.position[k]) << line;
}

// P's line alone reproduces the window's image: parsed back by luz render (with its preset applied)
// it gives the mesh, solve and passes the view ran with. Before, it carried only the camera, size,
// device, exposure and sliders: luz render then drew --direct pixel on its default 2 000-patch mesh
// and the window test had to add "--direct patch --quality draft" by hand.
TEST(ViewCamera, PrintedLineCarriesTheMeshSolveAndPassesOfTheView) {
    RenderOptions viewed = parseArguments("--quality draft --solver jacobi --contacts off --tolerance 1e-4 "
                                          "--max-iterations 40 --max-depth 3 --min-weight 0.02 --sky 0.5 "
                                          "--subdivide-threshold 0.05 --min-element-size 0.01 --light-samples 7 "
                                          "--refine-spp 8 --refine-contrast 0.4");
    applyQualityPreset(viewed);
    for (const bool reflections : {true, false}) {
        // The L toggle: the window draws --direct pixel's image or the radiosity B (patch).
        const bool directPixel = reflections;
        const std::string line = view::viewImageArguments(viewed, reflections, directPixel);
        RenderOptions back = parseArguments(line.substr(1));
        applyQualityPreset(back);
        EXPECT_EQ(back.direct, directPixel ? DirectMode::pixel : DirectMode::patch) << line;
        if (directPixel) EXPECT_EQ(back.lightSamples, 7u) << line;
        if (directPixel) EXPECT_EQ(back.refineSpp, 8u) << line;  // the window refines as render does
        if (directPixel) EXPECT_EQ(back.refineContrast, 0.4f) << line;
        EXPECT_EQ(back.reflections, reflections ? Reflections::on : Reflections::off) << line;
        EXPECT_EQ(back.maxPatches, viewed.maxPatches) << line;
        EXPECT_EQ(back.hemicube, viewed.hemicube) << line;
        EXPECT_EQ(back.contacts, viewed.contacts) << line;
        EXPECT_EQ(back.solver, viewed.solver) << line;
        EXPECT_EQ(back.tolerance, viewed.tolerance) << line;
        EXPECT_EQ(back.maxIterations, viewed.maxIterations) << line;
        EXPECT_EQ(back.maxDepth, viewed.maxDepth) << line;
        EXPECT_EQ(back.minWeight, viewed.minWeight) << line;
        EXPECT_EQ(back.sky, viewed.sky) << line;
        EXPECT_EQ(back.subdivideThreshold, viewed.subdivideThreshold) << line;
        EXPECT_EQ(back.minElementSize, viewed.minElementSize) << line;
    }
    // A patch size instead of a budget, and the defaults left out.
    RenderOptions sized = parseArguments("--patch-size 0.05");
    applyQualityPreset(sized);
    const std::string line = view::viewImageArguments(sized, false, true);
    RenderOptions back = parseArguments(line.substr(1));
    applyQualityPreset(back);
    EXPECT_EQ(back.patchSize, sized.patchSize) << line;
    EXPECT_EQ(back.maxPatches, 0u) << line;
    EXPECT_EQ(line.find("--solver"), std::string::npos) << line;
    EXPECT_EQ(line.find("--sky"), std::string::npos) << line;
    EXPECT_EQ(line.find("--refine"), std::string::npos) << line;
}

TEST(ViewCamera, PrintedCameraIsTheSameCameraAndImage) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    CameraController c(scene.cameras.at(0), scene.bounds.diagonal());
    CameraInput in;
    in.held[size_t(view::Motion::forward)] = in.held[size_t(view::Motion::left)] = 0.3;
    in.lookDx = 40.0, in.lookDy = 25.0;
    c.update(in);
    const Camera walked = c.camera();
    const std::string arguments = cameraArguments(walked);
    const Camera parsed = chooseCamera(scene, parseArguments(arguments));
    for (int k = 0; k < 3; ++k) {
        EXPECT_FLOAT_EQ(parsed.position[k], walked.position[k]) << arguments;
        EXPECT_NEAR(parsed.forward[k], walked.forward[k], 1e-6f) << arguments;  // via look-at = eye + forward
        EXPECT_NEAR(parsed.up[k], walked.up[k], 1e-7f) << arguments;
    }
    EXPECT_NEAR(parsed.yfov, walked.yfov, 1e-7f);
    EXPECT_EQ(parsed.znear, walked.znear);
    EXPECT_EQ(parsed.zfar, walked.zfar);

    // The same image: B = E (emitters only) keeps it cheap; every pixel must agree within 1e-5 of
    // the light's radiance (the direction differs by ~1e-7, far below a pixel).
    MeshingOptions m;
    m.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, m);
    const RasterMesh raster = makeRasterMesh(scene, mesh, vertexRadiosity(mesh, RadiosityProblem::fromScene(scene, mesh).emission));
    vk::Context context(test::validatedContext());
    GouraudRaster pass(context, 96, 96);
    const ImageRGB a = pass.render(raster, walked, scene.bounds.diagonal());
    const ImageRGB b = pass.render(raster, parsed, scene.bounds.diagonal());
    size_t differing = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) differing += std::abs(a.rgb[i] - b.rgb[i]) > 1e-5f;
    EXPECT_LE(differing, 3u) << "pixels whose coverage changed";
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(ViewCamera, PoseOptionsAreChecked) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    EXPECT_THROW(parseArguments("--eye 1,2"), UsageError);
    EXPECT_THROW(parseArguments("--eye 1,2,3,4"), UsageError);
    EXPECT_THROW(parseArguments("--eye 1,2,3 --look-at 1,2,3"), UsageError);
    EXPECT_THROW(chooseCamera(scene, parseArguments("--eye 0,0,0 --look-at 0,1,0 --up 0,1,0")), UsageError);
    EXPECT_THROW(parseArguments("--frames 3"), UsageError);  // luz view only
}

view::LiveSolverSettings draftSettings(Solver solver) {
    view::LiveSolverSettings s;
    s.solver = solver;
    s.hemicube = 32;
    s.solve.tolerance = 1e-4;
    return s;
}

double maxRelativeDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double scaleB = 1.0) {
    double maxB = 0.0, diff = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
        maxB = std::max({maxB, a[i].x, a[i].y, a[i].z});
        const glm::dvec3 d = glm::abs(a[i] - scaleB * b[i]);
        diff = std::max({diff, d.x, d.y, d.z});
    }
    return diff / maxB;
}

void runToEnd(view::LiveSolver& solver) {
    for (int slice = 0; slice < 100000 && !solver.done(); ++slice) solver.step(std::chrono::milliseconds(2));
    ASSERT_TRUE(solver.done());
}

class LiveSolverTest : public ::testing::TestWithParam<Solver> {};

TEST_P(LiveSolverTest, SlicedSolveIsTheBatchSolve) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 150;
    const PatchMesh mesh = meshScene(scene, m);
    view::LiveSolver live(scene, mesh, draftSettings(GetParam()));
    EXPECT_FALSE(live.done());
    live.step(std::chrono::microseconds(1));  // a slice this short still makes progress
    runToEnd(live);
    RadiositySettings batch;
    batch.solver = GetParam();
    batch.hemicube = 32;
    batch.solve.tolerance = 1e-4;
    const RadiositySolution reference = solveRadiosityCpu(scene, mesh, batch);
    const auto stats = live.stats();
    EXPECT_TRUE(stats.converged) << stats.message;
    EXPECT_EQ(stats.iterations, reference.result.iterations);
    // Same arithmetic in the same order: equal to rounding.
    EXPECT_LT(maxRelativeDifference(live.radiosity(), reference.result.radiosity), 1e-12);
    // The finished solve was held to the physical bounds, as luz render holds it (issue 16 item 3).
    EXPECT_TRUE(live.boundsChecked());
}

// A gold mirror (k_r per channel) gives the window three channels of form factors, as it gives the
// batch solve (tinted_specular_test.cpp checks those against grey mirrors): the same numbers.
TEST_P(LiveSolverTest, ATintedMirrorIsSolvedPerChannelAsInTheBatchSolve) {
    const test::MirrorBox box = test::mirrorBox(4, 0.6f, 1.0f, glm::vec3(0.95f, 0.64f, 0.27f));
    view::LiveSolver live(box.scene, box.mesh, draftSettings(GetParam()));
    runToEnd(live);
    RadiositySettings batch;
    batch.solver = GetParam();
    batch.hemicube = 32;
    batch.solve.tolerance = 1e-4;
    const RadiositySolution reference = solveRadiosityCpu(box.scene, box.mesh, batch);
    EXPECT_LT(maxRelativeDifference(live.radiosity(), reference.result.radiosity), 1e-12);
    // The walls are white and lit alike in every channel, but for what the mirror tints: red
    // comes back stronger than blue.
    const glm::dvec3 wall = reference.result.radiosity[2 * 16 + 5];  // the x = 0 wall, beside the mirror
    EXPECT_GT(wall.r, 1.05 * wall.b) << wall.r << " " << wall.b;
}

TEST_P(LiveSolverTest, EmissionChangeResolvesWithoutNewFormFactors) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 150;
    const PatchMesh mesh = meshScene(scene, m);
    view::LiveSolver live(scene, mesh, draftSettings(GetParam()));
    runToEnd(live);
    const auto first = live.radiosity();
    const uint64_t rows = live.stats().rowsMade;
    EXPECT_GT(rows, 0u);
    std::vector<float> scale(scene.materials.size(), 1.0f);
    for (size_t k = 0; k < scene.materials.size(); ++k)
        if (scene.materials[k].emits()) scale[k] = 2.5f;
    live.setEmissionScale(scale);
    EXPECT_FALSE(live.done());
    runToEnd(live);
    const auto stats = live.stats();
    // Every emitter x2.5: the same shooting order, so not one new row, and (linearity) B x2.5,
    // exactly up to rounding since each shot is the same arithmetic scaled.
    EXPECT_EQ(stats.rowsMade, rows);
    EXPECT_EQ(stats.rowsRemade, 0u);
    EXPECT_EQ(stats.restarts, 1u);
    EXPECT_LT(maxRelativeDifference(live.radiosity(), first, 2.5), 1e-9);
    // Restart (R): the same solution again, still from the rows already made.
    live.restart();
    runToEnd(live);
    EXPECT_EQ(live.stats().rowsMade, rows);
    EXPECT_LT(maxRelativeDifference(live.radiosity(), first, 2.5), 1e-9);
}

TEST(LiveSolver, PauseStopsProgress) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, m);
    view::LiveSolver live(scene, mesh, draftSettings(Solver::progressive));
    live.setPaused(true);
    EXPECT_FALSE(live.step(std::chrono::milliseconds(50)));
    EXPECT_EQ(live.stats().iterations, 0u);
    EXPECT_EQ(live.stats().rowsMade, 0u);
    live.setPaused(false);
    // The first slices make the rows (the column bound needs them all), then the shots start.
    bool changed = false;
    for (int k = 0; k < 200 && !changed; ++k) changed = live.step(std::chrono::milliseconds(5));
    EXPECT_TRUE(changed);
    EXPECT_GT(live.stats().iterations, 0u);
}

TEST(LiveSolver, OnlyLiveSolversAreAccepted) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 50;
    const PatchMesh mesh = meshScene(scene, m);
    EXPECT_THROW(view::LiveSolver(scene, mesh, draftSettings(Solver::direct)), UsageError);
}

TEST(ViewWireframe, OutlinesPatchesWithoutTheirInnerEdges) {
    // One grouped patch of two triangles (0,1,2) + (0,2,3) sharing the diagonal 0-2, and a
    // triangle patch (1,4,2) next to it sharing edge 1-2: 4 + 2 outline edges, each once.
    PatchMesh mesh;
    mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
    Patch grouped;
    grouped.corners = {0, 1, 2, 0};
    grouped.cornerCount = 3;
    grouped.firstExtra = 0;
    grouped.extraCount = 1;
    mesh.patches.push_back(grouped);
    PatchPolygon extra;
    extra.corners = {0, 2, 3, 0};
    extra.cornerCount = 3;
    extra.patch = 0;
    mesh.extraPolygons.push_back(extra);
    Patch triangle;
    triangle.corners = {1, 4, 2, 0};
    triangle.cornerCount = 3;
    mesh.patches.push_back(triangle);
    const auto lines = view::patchEdgeIndices(mesh);
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (size_t k = 0; k < lines.size(); k += 2) edges.insert({lines[k], lines[k + 1]});
    EXPECT_EQ(lines.size(), 12u);
    EXPECT_EQ(edges, (std::set<std::pair<uint32_t, uint32_t>>{{0, 1}, {1, 2}, {2, 3}, {0, 3}, {1, 4}, {2, 4}}));
}

// The wireframe is drawn from the raster mesh's vertex buffer, where every triangle corner has its
// own vertex (makeRasterMesh): the lines must be renumbered onto it, each with the positions of
// the patch-mesh edge it draws (exactly: the same floats).
TEST(ViewWireframe, LinesIndexTheRasterVerticesAtTheEdgesPositions) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions m;
    m.maxPatches = 50;
    const PatchMesh mesh = meshScene(scene, m);
    const std::vector<uint32_t> edges = view::patchEdgeIndices(mesh);
    const std::vector<uint32_t> lines = view::rasterEdgeIndices(mesh, edges);
    const RasterMesh raster = makeRasterMesh(scene, mesh, std::vector<glm::dvec3>(mesh.vertices.size(), glm::dvec3(1.0)));
    ASSERT_EQ(lines.size(), edges.size());
    for (size_t k = 0; k < lines.size(); ++k) {
        ASSERT_LT(lines[k], raster.vertices.size());
        EXPECT_EQ(raster.vertices[lines[k]].position, mesh.vertices[edges[k]]) << k;
    }
}

// With --subdivide-threshold the wireframe outlines the elements (the drawn mesh's outlines, hanging
// vertices included): more than twice as many lines as the patches' outlines on this Cornell box.
TEST(ViewWireframe, ElementOutlinesAreFinerThanPatches) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    RenderOptions o;
    o.hemicube = 32;
    o.subdivideThreshold = 0.05;
    MeshingOptions m;
    m.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, m);
    const view::ElementFrame v = view::solveElementView(scene, mesh, o);
    EXPECT_GT(v.display.mesh.size(), mesh.size());
    EXPECT_GT(v.outlineEdges.size(), 2 * view::patchEdgeIndices(mesh).size());
    EXPECT_EQ(v.outlineEdges, view::patchEdgeIndices(v.display.mesh));
}

// luz view's element solve in slices (view/element_view.h) on this Cornell box: the first frame
// comes before any work (one element per patch, not done), slices of 1 ms then reach exactly the
// solution luz render --device cpu's solve gives (the same vertex radiosity, bit for bit: the same
// stepper), the mesh changing during the run (a split) and not at the end; paused, a slice does
// nothing; a restart goes back to one element per patch.
TEST(ElementLiveSolve, FirstFrameAtOnceThenSlicesReachRendersSolution) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    RenderOptions o;
    o.hemicube = 32;
    o.subdivideThreshold = 0.05;
    MeshingOptions m;
    m.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, m);
    view::ElementLiveSolve solve(scene, mesh, o);
    using Change = view::ElementLiveSolve::Change;
    EXPECT_EQ(solve.step(std::chrono::seconds(0)), Change::mesh) << "the first frame takes the patches' mesh";
    EXPECT_EQ(solve.frame().display.mesh.size(), mesh.size());
    EXPECT_FALSE(solve.done());
    EXPECT_EQ(solve.step(std::chrono::seconds(0)), Change::none) << "no budget, no work";
    EXPECT_EQ(solve.stats().iterations, 0u);
    solve.setPaused(true);
    EXPECT_EQ(solve.step(std::chrono::hours(1)), Change::none);
    EXPECT_EQ(solve.stats().iterations, 0u);
    EXPECT_TRUE(solve.stats().paused);
    solve.setPaused(false);
    uint32_t slices = 0, meshChanges = 0;
    while (!solve.done()) {
        meshChanges += solve.step(std::chrono::milliseconds(1)) == Change::mesh;
        ASSERT_LT(++slices, 1000000u);
    }
    EXPECT_GT(meshChanges, 0u) << "the splits reach the window during the run";
    EXPECT_TRUE(solve.stats().converged) << solve.stats().message;
    // Held to the physical bounds once done, patches and elements (issue 16 item 3).
    EXPECT_TRUE(solve.boundsChecked());

    RadiositySettings s;
    s.hemicube = 32;
    s.elements.subdivision.threshold = 0.05;
    const RadiositySolution r = solveRadiosityCpu(scene, mesh, s);
    const ElementDisplay expected = elementDisplay(r.elements->elements, r.elements->elementRadiosity);
    ASSERT_EQ(solve.frame().display.mesh.size(), expected.mesh.size());
    EXPECT_EQ(solve.frame().display.vertexRadiosity, expected.vertexRadiosity);
    EXPECT_EQ(solve.frame().outlineEdges, view::patchEdgeIndices(expected.mesh));
    EXPECT_EQ(solve.stats().iterations, r.result.iterations);

    solve.restart();
    EXPECT_EQ(solve.step(std::chrono::seconds(0)), Change::mesh);
    EXPECT_EQ(solve.frame().display.mesh.size(), mesh.size());
    EXPECT_FALSE(solve.done());
    EXPECT_FALSE(solve.boundsChecked()) << "a new solve is checked anew";
    EXPECT_EQ(solve.stats().restarts, 1u);
}

// The emitter slider scales emission from a texture too (tests/data/wild/emissive_checker.gltf:
// its only light is a checker-textured emissive floor): at x2, as the radiosity equation is linear
// and the split rule relative, the same elements with every drawn vertex's B and H doubled (1e-9
// relative). Before, the slider scaled the material's factor but not the texture means the
// patches already held, so the first solve was not scaled at all, and the drawn H and emission
// texels were never scaled.
// As LiveSolver.SolveTimeStartsAgainAtARestart, with --subdivide-threshold: the panel's "this solve"
// is the current element solve's, from 0 at R or a light slider (it added up over restarts), while
// the form factors stay counted over the whole run.
TEST(ElementLiveSolve, SolveTimeStartsAgainAtARestart) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    RenderOptions o;
    o.hemicube = 32;
    o.subdivideThreshold = 0.1;
    MeshingOptions m;
    m.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, m);
    view::ElementLiveSolve solve(scene, mesh, o);
    while (!solve.done()) solve.step(std::chrono::milliseconds(50));
    const view::LiveSolverStats first = solve.stats();
    EXPECT_GT(first.solveSeconds, 0.0);
    solve.restart();
    EXPECT_EQ(solve.stats().solveSeconds, 0.0);
    EXPECT_EQ(solve.stats().formFactorSeconds, first.formFactorSeconds);
    while (!solve.done()) solve.step(std::chrono::milliseconds(50));
    const view::LiveSolverStats second = solve.stats();
    EXPECT_GT(second.formFactorSeconds, first.formFactorSeconds);  // element rows are made again
    solve.setEmissionScale(std::vector<float>(scene.materials.size(), 2.0f));
    EXPECT_EQ(solve.stats().solveSeconds, 0.0);
}

TEST(ElementLiveSolve, EmitterSliderScalesTexturedEmission) {
    const Scene scene = loadScene(test::dataPath("wild/emissive_checker.gltf"));
    RenderOptions o;
    o.hemicube = 32;
    o.subdivideThreshold = 0.05;
    MeshingOptions m;
    m.maxPatches = 64;
    const PatchMesh mesh = meshScene(scene, m);
    ASSERT_FALSE(mesh.texturing.empty());
    const view::ElementFrame one = view::solveElementView(scene, mesh, o);
    const view::ElementFrame two = view::solveElementView(scene, mesh, o, std::vector<float>(scene.materials.size(), 2.0f));
    ASSERT_EQ(one.display.mesh.size(), two.display.mesh.size());
    ASSERT_EQ(one.vertexH.size(), two.vertexH.size());
    auto near = [](const glm::dvec3& a, const glm::dvec3& b) {
        return glm::all(glm::lessThanEqual(glm::abs(a - b), glm::dvec3(1e-9 * std::max(1.0, glm::length(b)))));
    };
    double brightest = 0.0;
    for (size_t v = 0; v < one.display.vertexRadiosity.size(); ++v) {
        ASSERT_TRUE(near(two.display.vertexRadiosity[v], 2.0 * one.display.vertexRadiosity[v])) << v;
        brightest = std::max(brightest, one.display.vertexRadiosity[v].x);
    }
    for (size_t v = 0; v < one.vertexH.size(); ++v) ASSERT_TRUE(near(two.vertexH[v], 2.0 * one.vertexH[v])) << v;
    EXPECT_GT(brightest, 0.0);
    // What the raster pass draws at every textured corner (texture_pack.h's twin of the shader):
    // H / pi times the texel's reflectance plus the texel's emission, with the pack's L_e factors
    // scaled as the window scales them. It doubles too (1e-5 relative, floats); unscaled, the
    // emission term would stay.
    const TexturePack pack = makeTexturePack(scene);
    TexturePack scaled = pack;
    const std::vector<float> x2(scene.materials.size(), 2.0f);
    scaleTextureEmission(scaled, pack.materials, x2);
    const PatchMesh& d = one.display.mesh;
    size_t polygon = 0, corners = 0;
    for (uint32_t i = 0; i < d.size(); ++i)
        for (uint32_t k = 0; k < d.patches[i].polygonCount(); ++k, ++polygon) {
            if (!d.texturing.textured[i]) continue;
            const PatchPolygon p = d.polygon(i, k);
            for (uint32_t c = 0; c < p.cornerCount; ++c) {
                const glm::vec2 base = d.texturing.baseUv[polygon][c], emissive = d.texturing.emissiveUv[polygon][c];
                const glm::vec3 a = texturedRadiance(pack, d.patches[i].material, base, emissive,
                                                     glm::vec3(one.vertexH[p.corners[c]] / std::numbers::pi));
                const glm::vec3 b = texturedRadiance(scaled, d.patches[i].material, base, emissive,
                                                     glm::vec3(two.vertexH[p.corners[c]] / std::numbers::pi));
                for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(b[ch], 2.0f * a[ch], 1e-5f * std::max(1.0f, a[ch])) << i;
                ++corners;
            }
        }
    EXPECT_GT(corners, 0u);
}

INSTANTIATE_TEST_SUITE_P(Solvers, LiveSolverTest, ::testing::Values(Solver::progressive, Solver::jacobi),
                         [](const auto& info) { return std::string(solverName(info.param)); });

}  // namespace
}  // namespace luz
