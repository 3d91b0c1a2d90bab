// luz view's frame loop (see viewer.h).
#include "view/viewer.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "cli/camera_choice.h"
#include "cli/emission_scale.h"
#include "cli/stage_plan.h"
#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/light/sky_light.h"
#include "raytrace/trace_scene.h"
#include "render/output/atomic_file.h"
#include "render/camera_math.h"
#include "render/output/image_fit.h"
#include "raytrace/whitted_gpu.h"
#include "render/output/exr_io.h"
#include "render/output/png_io.h"
#include "render/raster/raster_mesh.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"
#include "view/input/camera_controller.h"
#include "view/element_view.h"
#include "view/input/key_actions.h"
#include "view/live_solver.h"
#include "view/window/overlay.h"
#include "view/window/present_pass.h"
#include "view/render_line.h"
#include "view/screenshot_name.h"
#include "view/scene_pass.h"
#include "view/window/swapchain.h"
#include "view/window/window.h"
#include "view/rays/window_ray_pass.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz::view {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

vk::ContextOptions windowContextOptions(const RenderOptions& options) {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = o.validation || options.validation;
    if (!options.vkDevice.empty()) o.device = options.vkDevice;
    o.instanceExtensions = Window::requiredInstanceExtensions();
    o.swapchain = true;
    return o;
}

std::pair<uint32_t, uint32_t> windowSize(const RenderOptions& o, const Camera& camera) {
    return {o.width, imageHeight(camera, o.width, o.height)};  // as luz render sizes its image
}

LiveSolverSettings solverSettings(const RenderOptions& o, const Scene& scene) {
    LiveSolverSettings s;
    s.sky.radiance = skyRadianceFor(scene, o.sky);  // as luz render: only scenes with no light
    s.solver = o.solver;
    s.hemicube = o.hemicube;
    s.solve.tolerance = o.tolerance;
    s.solve.maxIterations = o.maxIterations;
    if (o.memoryBudget) s.memoryBudgetBytes = o.memoryBudget;
    s.specular = {o.maxDepth, o.minWeight};
    s.causticRays = o.causticRays;
    return s;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

std::string quoted(const std::string& s) {
    return s.find_first_of(" '\"\\$") == std::string::npos ? s : "'" + s + "'";
}

}  // namespace

struct Viewer::State {
    RenderOptions options;
    Scene scene;
    std::string cameraBase;  // --camera of the printed camera: the glTF camera last jumped to
    Window window;
    vk::Context context;
    Surface surface;
    Swapchain swapchain;
    // Made after the window's size is known to fit the device (fitThenMesh): no meshing for an
    // image that cannot be drawn.
    PatchMesh mesh;
    VertexInterpolation interpolate{mesh};  // the mesh's vertex weights, made once (vertex_radiosity.h)
    LiveSolver solver;
    ScenePass scenePass;
    PresentPass presentPass;
    Overlay overlay;
    CameraController camera;
    vk::GpuTimer frameTimer, sceneTimer;
    Semaphore acquired;
    vk::Handle<VkFence, vkDestroyFence> fence;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    RasterMesh rasterMesh;
    std::vector<glm::dvec3> vertexB;
    std::vector<glm::dvec3> vertexH;  // irradiance at textured patches' vertices (empty: untextured)
    // --subdivide-threshold: the element solve, in slices, shown instead of the live solver's patches.
    std::unique_ptr<ElementLiveSolve> elements;
    const PatchMesh& shownMesh() const { return elements ? elements->frame().display.mesh : mesh; }
    // The ray pass (reflections, and --direct pixel at rest): the trace scene, tracers and the
    // device's or the CPU twin's pass (view/rays/window_ray_pass). Made once the device is known.
    std::unique_ptr<WindowRayPass> rays;
    bool rayOnGpu = false;
    // The sky's radiance where a pixel or a ray sees no surface: L for scenes with no light (as luz
    // render: raytrace/light/sky_light.h), else 0.
    glm::vec3 sky{0.0f};
    std::vector<uint32_t> emitterMaterials;
    std::vector<float> emissionScale;          // per material, as the sliders set it (empty: all 1)
    std::vector<glm::vec4> packedMaterials;    // the texture pack's material records as packed
    PanelControls controls;
    PanelInfo info;
    bool needRecreate = false;
    Clock::time_point lastExposure{};
    bool exposureStale = true;
    std::vector<double> recentMs;
    std::vector<std::pair<std::string, double>> stages;  // this frame's, shown in the next

    State(const RenderOptions& o, Scene&& loaded, const Camera& start, std::pair<uint32_t, uint32_t> size)
        : options(o),
          scene(std::move(loaded)),
          cameraBase(o.camera),
          window("luz view: " + scene.source.filename().string(), size.first, size.second),
          context(windowContextOptions(o)),
          surface(context.instance(), window),
          swapchain(context, surface.handle(), window.framebufferSize(), o.vsync),
          mesh(fitThenMesh(context, swapchain.extent(), scene, options)),
          solver(scene, mesh, solverSettings(options, scene)),
          scenePass(context, swapchain.extent()),
          presentPass(context, swapchain.renderPass(), swapchain.srgbFormat()),
          overlay(context, window, swapchain),
          camera(start, scene.bounds.diagonal()),
          frameTimer(context, 8),
          sceneTimer(context, 2),
          acquired(makeSemaphore(context.device())) {
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VkFence f = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFence(context.device(), &fenceInfo, nullptr, &f));
        fence = vk::Handle<VkFence, vkDestroyFence>(context.device(), f);
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = context.commandPool();
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        VK_CHECK(vkAllocateCommandBuffers(context.device(), &alloc, &cmd));
        sky = glm::vec3(float(skyRadianceFor(scene, o.sky)));
        vertexB = interpolate(solver.radiosity());
        vertexH = texturedVertexIrradiance(mesh, solver.radiosity());  // textured patches (raster_mesh.h)
        rasterMesh = makeRasterMesh(scene, mesh, vertexB, vertexH);
        rasterMesh.background = sky;  // pixels that see no surface see the sky
        // --device auto: the ray pass where cli/stage_plan.h puts it for this device.
        rayOnGpu = planStages(o.device, context.report(), 0, gpuTracerMaxDepth()).reflections == Device::gpu;
        if (rayOnGpu && o.maxDepth > gpuTracerMaxDepth()) {
            log::warn(strf("--max-depth %u is above the GPU ray pass's %u: the reflection pass runs on the CPU twin",
                           o.maxDepth, gpuTracerMaxDepth()));
            rayOnGpu = false;
        }
        rays = std::make_unique<WindowRayPass>(context, scene, options, rayOnGpu, sky);
        if (o.subdivideThreshold > 0.0) {
            // Nothing is solved yet: the first frame shows the emitters and the ambient estimate.
            elements = std::make_unique<ElementLiveSolve>(scene, mesh, options);  // its hemicube fitted to the mesh
            elements->step(std::chrono::seconds(0));  // takes the pending first mesh, does no work
            solver.setPaused(true);  // the patches' live solve is not shown
            vertexB = elements->frame().display.vertexRadiosity;
            vertexH = elements->frame().vertexH;
            rasterMesh = makeRasterMesh(scene, shownMesh(), vertexB, vertexH);
            rasterMesh.background = sky;  // pixels that see no surface see the sky
            info.elements = shownMesh().size();
        }
        controls.wireframe = o.wireframe;
        controls.directPixel = o.direct == DirectMode::pixel;
        scenePass.setMesh(rasterMesh, rasterEdgeIndices(shownMesh(), elements ? elements->frame().outlineEdges
                                                                              : patchEdgeIndices(mesh)));
        showSource(scenePass.colorView());
        packedMaterials = rasterMesh.textures.materials;
        for (uint32_t m = 0; m < scene.materials.size(); ++m)
            if (scene.materials[m].emits()) {
                emitterMaterials.push_back(m);
                info.emitterNames.push_back(scene.materials[m].name.empty() ? "material " + std::to_string(m)
                                                                            : scene.materials[m].name);
            }
        // --emission-scale starts the light sliders where a printed view left them.
        const std::vector<float> given = emissionScalePerMaterial(scene, o.emissionScale);
        for (uint32_t m : emitterMaterials) controls.emissionScale.push_back(given[m]);
        controls.emissionChanged = std::any_of(given.begin(), given.end(), [](float f) { return f != 1.0f; });
        controls.reflections = o.reflections == Reflections::on ||
                               (o.reflections == Reflections::automatic &&
                                std::any_of(scene.materials.begin(), scene.materials.end(),
                                            [](const Material& m) { return m.specular(); }));
        if (o.exposure > 0.0f) controls.autoExposure = false, controls.referenceExposure = o.exposure;
        info.device = context.report().name;
        info.screenshotDir = std::filesystem::absolute(o.screenshotDir).lexically_normal().string();
        info.rayOnGpu = rayOnGpu;
        info.samplesPerPixel = std::max(o.spp, 1u);
    }
    ~State() {
        if (cmd) vkFreeCommandBuffers(context.device(), context.commandPool(), 1, &cmd);
    }

    // As luz render checks its image before work (render/output/image_fit.h): the window's scene pass and
    // the reflection pass's raster are held at once, two sets of raster targets. A window too large
    // for the device is refused naming the largest size that fits, not
    // VK_ERROR_OUT_OF_DEVICE_MEMORY after the meshing and form factors.
    // The hemicube is then fitted to the mesh (fitHemicubeToMesh), as luz render fits it.
    static PatchMesh fitThenMesh(vk::Context& context, VkExtent2D extent, const Scene& scene, RenderOptions& o) {
        checkImageFits(context, extent.width, extent.height, 2);
        PatchMesh mesh = meshScene(scene, meshing(o));
        fitHemicubeToMesh(o, mesh.size());
        return mesh;
    }

    static MeshingOptions meshing(const RenderOptions& o) {
        MeshingOptions m;
        m.patchSize = o.patchSize;
        m.maxPatches = o.maxPatches;
        m.resolveContacts = o.contacts;
        return m;
    }

    glm::mat4 clipFromWorldNow() const {
        const VkExtent2D e = scenePass.extent();
        return clipFromWorld(camera.camera(), float(e.width) / float(e.height), scene.bounds.diagonal());
    }

    // The sliders' emission scale per material, into the drawn emission textures too (the solvers
    // take it from emissionScale).
    void applyEmissionScale() {
        emissionScale.assign(scene.materials.size(), 1.0f);
        for (size_t k = 0; k < emitterMaterials.size(); ++k) emissionScale[emitterMaterials[k]] = controls.emissionScale[k];
        rays->reset();  // the direct light's emitters are the trace scene's: made again, scaled
        if (rasterMesh.textures.empty()) return;
        scaleTextureEmission(rasterMesh.textures, packedMaterials, emissionScale);
        scenePass.updateMaterials(rasterMesh);
    }

    // A new element frame: its vertex radiosity, and with meshChanged its mesh and outlines too
    // (the textures, packed once, stay; the ray pass's scene is made again at its next frame).
    void showElements(bool meshChanged) {
        const ElementFrame& f = elements->frame();
        vertexB = f.display.vertexRadiosity;
        vertexH = f.vertexH;
        TexturePack textures = std::move(rasterMesh.textures);
        rasterMesh = makeRasterMesh(scene, shownMesh(), vertexB, vertexH, false);
        rasterMesh.background = sky;  // pixels that see no surface see the sky
        rasterMesh.textures = std::move(textures);
        if (meshChanged) {
            scenePass.setMesh(rasterMesh, rasterEdgeIndices(shownMesh(), f.outlineEdges));
            rays->reset();  // the tracers refer to the trace scene, whose geometry changes
            info.elements = shownMesh().size();
        } else {
            scenePass.updateRadiance(rasterMesh);
            rays->solutionChanged();
        }
        exposureStale = true;
    }

    // What the ray pass is asked for now: the toggles, --direct pixel once the solve is done, the camera.
    RayFrameInputs rayInputs() const {
        RayFrameInputs in;
        in.reflections = controls.reflections;
        in.wireframe = controls.wireframe;
        in.directActive = controls.directPixel && (elements ? elements->done() : solver.done());
        in.clip = clipFromWorldNow();
        in.camera = camera.camera();
        return in;
    }

    // The trace scene's corner radiance (WindowRayPass): the solution shown (vertexB, vertexH), or
    // with `direct` that solution without its direct light, over the same mesh.
    std::vector<glm::vec3> traceRadiance(bool direct, std::vector<glm::dvec3>& textured) const {
        if (!direct) {
            textured = vertexH;
            return radianceFromRadiosity(vertexB);
        }
        if (elements) {
            ElementFrame f = elements->indirectFrame();
            textured = std::move(f.vertexH);
            return radianceFromRadiosity(f.display.vertexRadiosity);
        }
        const std::vector<glm::dvec3> R = solver.indirectRadiosity();
        textured = texturedVertexIrradiance(mesh, R, emissionScale);
        return radianceFromRadiosity(interpolate(R));
    }

    // The present pass's source: the scene target, or the sum of a still view's samples (--spp).
    // Between frames only (the last one's fence is waited).
    VkImageView shownSource = VK_NULL_HANDLE;
    void showSource(VkImageView view) {
        if (view == shownSource) return;
        presentPass.setSource(view);
        shownSource = view;
    }

    void recreate() {
        rays->targetsRecreated();
        window.waitWhileMinimised();
        swapchain.recreate(window.framebufferSize());
        scenePass.resize(swapchain.extent());
        shownSource = VK_NULL_HANDLE;
        showSource(scenePass.colorView());
        overlay.onSwapchainRecreated(swapchain);
        needRecreate = false;
        exposureStale = true;
    }

    std::string renderCommandLine() const {
        const VkExtent2D e = scenePass.extent();
        std::string line = "luz render " + quoted(scene.source.string()) + strf(" --width %u --height %u", e.width, e.height);
        if (options.sceneIndex >= 0) line += " --scene " + std::to_string(options.sceneIndex);
        if (!cameraBase.empty()) line += " --camera " + quoted(cameraBase);
        // What else makes the image: the device (GPU or CPU stages, the ray pass), the exposure the
        // PNG gets, the light sliders.
        line += options.device == Device::cpu ? " --device cpu" : options.device == Device::gpu ? " --device gpu" : " --device auto";
        line += strf(" --exposure %.4g", double(controls.exposure()));
        line += emissionScaleArgument(scene, emissionScale);
        // The mesh, the solve and the passes the window draws (view/render_line.h).
        line += viewImageArguments(options, controls.reflections, controls.directPixel);
        return line + " " + cameraArguments(camera.camera(), scene.worldOrigin);
    }

    // The image a frame shows, in linear radiance: the scene target read back (after a frame).
    ImageRGB readScene() {
        if (std::optional<ImageRGB> traced = rays->complete(rayInputs(), rasterMesh, scene.bounds.diagonal(), scenePass))
            return std::move(*traced);
        context.submitAndWait("view readback", [&](VkCommandBuffer c) { scenePass.recordReadback(c); });
        return scenePass.readback();
    }

    void screenshot(const std::filesystem::path& png) {
        const ImageRGB image = readScene();
        // As luz render exposes its PNG: automatic exposure of this very image (times the stops).
        if (controls.autoExposure) controls.referenceExposure = autoExposure(image);
        const float exposure = controls.exposure();
        const auto exr = std::filesystem::path(png).replace_extension(".exr");
        writePng(png, image.width, image.height, toneMapSrgb8(image, exposure));
        writeExr(exr, image);
        info.lastScreenshot = "wrote " + png.string() + " (+ .exr)";
        log::info(info.lastScreenshot);
    }
};

Viewer::Viewer(const RenderOptions& optionsIn) {
    RenderOptions options = optionsIn;
    applyQualityPreset(options);
    checkScreenshotDir(options.screenshotDir);
    const auto screenshotExr = std::filesystem::path(options.screenshot).replace_extension(".exr");
    if (!options.screenshot.empty()) {
        checkWritableDestination(options.screenshot);
        checkWritableDestination(screenshotExr);
    }
    Scene scene = loadScene(options.scene, {}, options.sceneIndex);
    // After the load, as luz render: a scene that is not one is named as such first.
    checkDistinctFiles({{"the scene", options.scene}, {"--screenshot", options.screenshot},
                        {"the EXR beside --screenshot", options.screenshot.empty() ? "" : screenshotExr},
                        {"--stats", options.stats}});
    const Camera start = chooseCamera(scene, options);
    const auto size = windowSize(options, start);
    s_ = std::make_unique<State>(options, std::move(scene), start, size);
    log::info(strf("%s: %zu patches, hemicube %u, %s solve live on the CPU; window %u x %u on %s (%s)",
                   s_->scene.source.string().c_str(), s_->mesh.size(), s_->options.hemicube, solverName(options.solver),
                   s_->swapchain.extent().width, s_->swapchain.extent().height, s_->context.report().name.c_str(),
                   s_->swapchain.presentMode() == VK_PRESENT_MODE_FIFO_KHR ? "vsync" : "no vsync"));
}

Viewer::~Viewer() = default;

void Viewer::setReflections(bool on) { s_->controls.reflections = on; }

bool Viewer::reflections() const { return s_->controls.reflections; }

void Viewer::setDirectPixel(bool on) { s_->controls.directPixel = on; }

double Viewer::directProgress() const { return s_->info.directProgress; }

uint32_t Viewer::samplesSummed() const { return s_->rays->samplesSummed(); }

double Viewer::refineProgress() const { return s_->rays->refineProgress(); }

uint32_t Viewer::samplesPerPixel() const { return s_->rays->samplesPerPixel(); }

const std::vector<std::pair<std::string, double>>& Viewer::frameStages() const { return s_->stages; }

Camera Viewer::camera() const { return s_->camera.camera(); }

void Viewer::setCamera(const Camera& camera) {
    s_->camera.reset(camera);
    s_->exposureStale = true;
}

ViewReport Viewer::run(const FrameHook& hook) {
    State& s = *s_;
    const RenderOptions& o = s.options;
    GLFWwindow* w = s.window.handle();
    ViewReport report;
    report.device = s.context.report().name;
    double lastX = 0.0, lastY = 0.0;
    glfwGetCursorPos(w, &lastX, &lastY);
    auto frameStart = Clock::now();
    uint64_t countedFrames = 0;
    double lastSliceMs = 0.0;
    bool resizedByScript = false;

    for (uint64_t frame = 0; !s.window.shouldClose(); ++frame) {
        const auto now = Clock::now();
        const double dt = std::chrono::duration<double>(now - frameStart).count();
        if (frame > 0) {
            report.frameMs.push_back(dt * 1e3);
            s.recentMs.push_back(dt * 1e3);
            if (s.recentMs.size() > 30) s.recentMs.erase(s.recentMs.begin());
        }
        frameStart = now;
        auto tInput = Clock::now();
        s.window.pollEvents();
        // The overlay shows the previous frame's stages: GPU times are known only after its fence.
        s.info.stageMs = std::move(s.stages);
        s.stages.clear();

        // Input from GLFW's event queue: every press since the last frame acts, however short the
        // tap; the fly keys move for the wall time they were held (view/input/input_state.h).
        const KeyFrame keys = s.window.takeKeys();
        const bool typing = s.overlay.wantsKeyboard();
        for (const int key : keys.presses) {
            const KeyEffect effect = applyKeyPress(key, typing, s.scene.cameras.size(), s.controls);
            if (effect.quit) s.window.requestClose();
            if (effect.camera >= 0) {
                s.camera.reset(s.scene.cameras[size_t(effect.camera)]);
                s.cameraBase = std::to_string(effect.camera);
            }
        }
        CameraInput in;
        if (!typing) in.held = keys.held, in.fast = keys.fast;
        double x = 0.0, y = 0.0;
        glfwGetCursorPos(w, &x, &y);
        if (glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS && !s.overlay.wantsMouse())
            in.lookDx = x - lastX, in.lookDy = y - lastY;
        lastX = x, lastY = y;
        if (s.camera.update(in)) s.exposureStale = true;
        s.stages.push_back({"events + input (CPU)", msSince(tInput)});

        // The solve keeps its share of the frame whatever the ray pass costs: its slice follows the
        // last frame's ray pass (live_solver.h). Not the whole frame: a vsync wait would feed back.
        const double slice = solveSliceMs(o.sliceMilliseconds, s.info.rayPassMs);
        const auto sliceStart = Clock::now();
        // Solve controls, then one slice of the solve. With elements the element solve takes the
        // slice (from the second frame on, so the first shows at once): a shot updates the vertex
        // radiosity, a split (or a restart, back to one element per patch) the whole mesh.
        if (s.elements) {
            s.elements->setPaused(s.controls.paused);
            if (s.controls.emissionChanged) {
                s.applyEmissionScale();
                s.elements->setEmissionScale(s.emissionScale);
            } else if (s.controls.restart) {
                s.elements->restart();
            }
            s.controls.emissionChanged = s.controls.restart = false;
            const auto t1 = Clock::now();
            const auto change = s.elements->step(std::chrono::duration<double, std::milli>(frame > 0 ? slice : 0.0));
            s.stages.push_back({"element slice (CPU)", msSince(t1)});
            if (change != ElementLiveSolve::Change::none) s.showElements(change == ElementLiveSolve::Change::mesh);
        }
        s.solver.setPaused(s.controls.paused || s.elements);
        if (s.controls.emissionChanged) {
            s.applyEmissionScale();
            s.solver.setEmissionScale(s.emissionScale);
        } else if (s.controls.restart) {
            s.solver.restart();
        }
        const bool reset = s.controls.emissionChanged || s.controls.restart;
        s.controls.emissionChanged = s.controls.restart = false;
        auto t0 = Clock::now();
        const bool changed = s.solver.step(std::chrono::duration<double, std::milli>(slice)) || reset;
        s.stages.push_back({"solve slice (CPU)", msSince(t0)});
        s.info.solveSliceMs = msSince(t0);
        if (changed) {
            t0 = Clock::now();
            s.vertexB = s.interpolate(s.solver.radiosity());
            s.vertexH = texturedVertexIrradiance(s.mesh, s.solver.radiosity(), s.emissionScale);
            TexturePack textures = std::move(s.rasterMesh.textures);  // packed once, at the start
            s.rasterMesh = makeRasterMesh(s.scene, s.mesh, s.vertexB, s.vertexH, false);
            s.rasterMesh.background = s.sky;  // pixels that see no surface see the sky
            s.rasterMesh.textures = std::move(textures);
            s.rays->solutionChanged();
            s.scenePass.updateRadiance(s.rasterMesh);
            s.exposureStale = true;
            s.stages.push_back({"vertex update (CPU)", msSince(t0)});
        }
        lastSliceMs = msSince(sliceStart);
        if (s.elements) s.info.solveSliceMs = lastSliceMs;
        const LiveSolverStats stats = s.elements ? s.elements->stats() : s.solver.stats();
        if (stats.done && !report.solveDoneFrame) {
            report.solveDoneFrame = frame + 1;
            log::info(stats.message);
        }

        if (s.window.takeResized() || s.needRecreate || s.swapchain.extent().width != s.window.framebufferSize().width ||
            s.swapchain.extent().height != s.window.framebufferSize().height)
            s.recreate();
        uint32_t imageIndex = 0;
        t0 = Clock::now();
        if (!s.swapchain.acquire(s.acquired, &imageIndex)) {
            s.recreate();
            continue;
        }
        s.stages.push_back({"acquire (CPU)", msSince(t0)});

        // Overlay figures for this frame.
        t0 = Clock::now();
        s.info.frameMs = median(s.recentMs);
        s.info.solve = stats;
        s.info.width = s.scenePass.extent().width, s.info.height = s.scenePass.extent().height;
        s.overlay.build(s.info, s.controls);
        s.stages.push_back({"overlay build (CPU)", msSince(t0)});

        // The patch wireframe is drawn only without the reflection pass.
        const glm::vec3 wire = glm::vec3(0.1f, 0.9f, 0.2f) / std::max(s.controls.exposure(), 1e-6f);
        // The ray pass: the reflections, and --direct pixel once the solve is done (at rest).
        const RayFrameInputs rayIn = s.rayInputs();
        s.info.solveDone = s.elements ? s.elements->done() : s.solver.done();
        const RayFrame rayFrame =
            s.rays->prepare(rayIn, s.shownMesh(), s.emissionScale,
                            [&s](bool direct, std::vector<glm::dvec3>& textured) { return s.traceRadiance(direct, textured); },
                            s.scenePass, s.stages);
        const bool keepScene = rayFrame.draw == RayFrame::Draw::keep;  // the target already shows this frame's image
        const bool wantExposure = s.controls.autoExposure && s.exposureStale && !keepScene &&
                                  std::chrono::duration<double>(Clock::now() - s.lastExposure).count() > 0.25;

        const auto tRecord = Clock::now();
        VK_CHECK(vkResetCommandBuffer(s.cmd, 0));
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VK_CHECK(vkBeginCommandBuffer(s.cmd, &begin));
        s.frameTimer.reset(s.cmd);
        s.rays->record(s.cmd, rayFrame, s.scenePass, rayIn, s.frameTimer);
        if (rayFrame.draw == RayFrame::Draw::plain) {
            const uint32_t scope = s.frameTimer.begin(s.cmd, "scene raster (GPU)");
            s.scenePass.record(s.cmd, rayFrame.rasterClip, s.controls.wireframe, wire);
            s.frameTimer.end(s.cmd, scope);
        }
        if (wantExposure) s.scenePass.recordReadback(s.cmd);
        VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        pass.renderPass = s.swapchain.renderPass();
        pass.framebuffer = s.swapchain.framebuffer(imageIndex);
        pass.renderArea = {{0, 0}, s.swapchain.extent()};
        // --spp at rest: the mean of the samples summed (their sum scaled by 1 / count), else the target.
        s.showSource(rayFrame.summed ? s.rays->sum()->view() : s.scenePass.colorView());
        const float scale = rayFrame.summed ? 1.0f / float(rayFrame.summed) : 1.0f;
        const uint32_t presentScope = s.frameTimer.begin(s.cmd, "tone map (GPU)");
        vkCmdBeginRenderPass(s.cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
        s.presentPass.record(s.cmd, s.swapchain.extent(), s.controls.exposure() * scale);
        s.frameTimer.end(s.cmd, presentScope);
        const uint32_t overlayScope = s.frameTimer.begin(s.cmd, "overlay (GPU)");
        s.overlay.record(s.cmd);
        s.frameTimer.end(s.cmd, overlayScope);
        vkCmdEndRenderPass(s.cmd);
        VK_CHECK(vkEndCommandBuffer(s.cmd));
        s.stages.push_back({"record (CPU)", msSince(tRecord)});

        const VkSemaphore waitSemaphore = s.acquired, signalSemaphore = s.swapchain.renderFinished(imageIndex);
        const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.waitSemaphoreCount = 1;
        submit.pWaitSemaphores = &waitSemaphore;
        submit.pWaitDstStageMask = &waitStage;
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &s.cmd;
        submit.signalSemaphoreCount = 1;
        submit.pSignalSemaphores = &signalSemaphore;
        const VkFence f = s.fence;
        t0 = Clock::now();
        VK_CHECK(vkResetFences(s.context.device(), 1, &f));
        VK_CHECK(vkQueueSubmit(s.context.queue(), 1, &submit, f));
        s.stages.push_back({"submit (CPU)", msSince(t0)});
        t0 = Clock::now();
        s.context.waitFence(f, "view frame");
        s.stages.push_back({"fence wait (CPU)", msSince(t0)});
        double rayGpuMs = -1.0;
        for (const auto& scope : s.frameTimer.read()) {
            s.stages.push_back({scope.name, scope.milliseconds});
            if (scope.name == "ray pass (GPU)") rayGpuMs = scope.milliseconds;
        }
        // What the ray pass took this frame (the next frame's solve slice follows it): the CPU
        // twin's wall time, the device pass's timestamps.
        s.rays->finished(rayFrame, rayGpuMs, s.stages);
        s.info.rayPassMs = s.rays->passMilliseconds();
        s.info.rayPixels = s.rays->pixelsTraced();
        s.info.directProgress = s.rays->directProgress();
        s.info.samplesSummed = s.rays->samplesSummed();
        s.info.refinedPixels = s.rays->refinedPixels();
        s.info.refineProgress = s.rays->refineProgress();
        if (wantExposure) {
            t0 = Clock::now();
            s.controls.referenceExposure = autoExposure(s.scenePass.readback());
            s.lastExposure = Clock::now();
            s.exposureStale = false;
            s.stages.push_back({"auto exposure (CPU)", msSince(t0)});
        }
        t0 = Clock::now();
        if (!s.swapchain.present(imageIndex)) s.needRecreate = true;
        s.stages.push_back({"present (CPU)", msSince(t0)});

        // Requests that act on the finished frame.
        if (s.controls.printCamera) {
            std::printf("%s\n", s.renderCommandLine().c_str());
            std::fflush(stdout);
            s.controls.printCamera = false;
        }
        if (s.controls.screenshot) {
            s.screenshot(screenshotPath(o.screenshotDir, s.scene.source.stem().string(), std::chrono::system_clock::now()));
            s.controls.screenshot = false;
        }
        const bool solveDone = s.elements ? s.elements->done() : s.solver.done();
        if (!solveDone) ++report.framesBeforeSolveDone;
        if (frame == 0) report.firstFrameElements = s.elements ? s.shownMesh().size() : 0;
        if (o.frames && (!o.framesAfterSolve || solveDone)) ++countedFrames;
        if (o.resizeWidth && !resizedByScript && countedFrames >= (o.frames + 1) / 2) {
            s.window.setSize(o.resizeWidth, o.resizeHeight);
            resizedByScript = true;
        }
        if (hook.afterFrame && !hook.afterFrame(frame, solveDone)) break;
        if (o.frames && countedFrames >= o.frames) break;
    }
    report.frames = report.frameMs.size() + 1;
    const LiveSolverStats stats = s.elements ? s.elements->stats() : s.solver.stats();
    report.elements = s.elements ? s.shownMesh().size() : 0;
    report.iterations = stats.iterations;
    report.measure = stats.measure;
    report.converged = stats.converged;
    report.rowsMade = stats.rowsMade;
    report.rowsRemade = stats.rowsRemade;
    report.swapchainRecreations = s.swapchain.recreations();
    report.width = s.scenePass.extent().width, report.height = s.scenePass.extent().height;
    report.validationErrors = s.context.validationErrors();
    report.directPixel = s.controls.directPixel;
    report.directProgress = s.info.directProgress;
    report.samplesSummed = s.info.samplesSummed;
    report.samplesPerPixel = s.rays->samplesPerPixel();
    report.refinedPixels = s.rays->refinedPixels();
    report.refineProgress = s.rays->refineProgress();
    if (report.validationErrors > 0)
        throw Error(strf("%u Vulkan validation error(s) (printed above); no screenshot written", report.validationErrors));
    if (o.printCamera) std::printf("%s\n", s.renderCommandLine().c_str());
    if (!o.screenshot.empty()) s.screenshot(o.screenshot);
    return report;
}

}  // namespace luz::view
