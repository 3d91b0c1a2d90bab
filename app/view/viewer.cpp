// luz view's frame loop (see viewer.h).
#include "view/viewer.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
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
#include "raytrace/trace_textures.h"
#include "render/output/atomic_file.h"
#include "render/camera_math.h"
#include "render/composite.h"
#include "render/raster/gouraud_raster.h"
#include "render/output/image_fit.h"
#include "raytrace/whitted_gpu.h"
#include "render/output/exr_io.h"
#include "render/output/png_io.h"
#include "render/raster/raster_mesh.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"
#include "view/input/camera_controller.h"
#include "view/device_ray_pass.h"
#include "view/host_ray_pass.h"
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
    // The reflection pass runs as `luz render` does: the scene pass with its visibility buffer,
    // then the ray trees on the device (raytrace/whitted_gpu) or, with --device cpu, the CPU twin.
    // A screenshot through the CPU twin draws its own raster (render's) and composites on the host.
    std::unique_ptr<GouraudRaster> rayRaster;
    std::optional<TraceScene> traceScene;  // made once; its radiance follows the solution
    bool traceRadianceStale = false;
    // The GPU tracer is built once (accelerator, light buffers) and kept: a new solution re-uploads
    // only the corner radiance.
    std::unique_ptr<GpuWhittedTracer> rayTracer;
    // With the GPU tracer the pass stays on the device: pixels listed, traced and composited in the
    // frame's command buffer (view/device_ray_pass). Made with the tracer, reset with it.
    std::unique_ptr<DeviceRayPass> deviceRays;
    // With --device cpu (and on lavapipe, cli/stage_plan.h) the CPU twin: one tracer for the run
    // (made with the trace scene, reset with it) and its pass's per-pixel cache.
    std::unique_ptr<WhittedTracer> cpuTracer;
    HostRayPass hostRays;
    // The CPU twin's frames at rest keep the view's raster in the scene target and add only the
    // new trees; once the view is complete (either pass) the target keeps its composite: nothing
    // is drawn again until the view, the solution or a toggle changes.
    std::unique_ptr<DeviceRayPass> hostTrees;   // the CPU twin's trees into the target (host-fed)
    std::vector<uint32_t> hostPixels;           // this frame's: pixel indices
    std::vector<glm::vec4> hostRadiance;        // ... and their radiance
    bool hostTargetCurrent = false;             // the target holds this view's raster and host trees
    bool passViewChanged = true;          // a new view or solution since the device or host pass last ran
    bool passComplete = false;            // the scene target holds the ray pass's whole composite
    bool passCompleteAllPixels = false;   // ... for this allPixels mode
    bool deviceTargetCurrent = false;     // the target holds the device pass's allPixels composite of this view
    bool traceHasSpecular = false;  // a material of the trace scene is specular
    // --direct pixel in the window (issue 18): once the solve is done, the ray pass's tracers add
    // each pixel's direct light by shadow rays to the solution without its direct part
    // (raytrace/light/indirect_light.h), every pixel's tree traced while the camera rests. The
    // trace scene's radiance is that indirect part then, the solution B otherwise.
    std::optional<std::vector<glm::vec3>> cornersPatch, cornersDirect;  // traceCorners' (this solution's)
    bool directShown = false;     // the trace scene holds the indirect part, the tracers shade direct light
    bool rayViewChanged = false;  // a new solution since the device ray pass last ran
    glm::mat4 lastRayClip{0.0f};  // the camera it last ran with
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
          mesh(fitThenMesh(context, swapchain.extent(), scene, o)),
          solver(scene, mesh, solverSettings(o, scene)),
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
        vertexB = vertexRadiosity(mesh, solver.radiosity());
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
        if (o.subdivideThreshold > 0.0) {
            // Nothing is solved yet: the first frame shows the emitters and the ambient estimate.
            elements = std::make_unique<ElementLiveSolve>(scene, mesh, o);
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
        if (o.rayStride == 1) hostRays.setBudgetMilliseconds(std::numeric_limits<double>::infinity());
        scenePass.setMesh(rasterMesh, rasterEdgeIndices(shownMesh(), elements ? elements->frame().outlineEdges
                                                                              : patchEdgeIndices(mesh)));
        presentPass.setSource(scenePass.colorView());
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
    }
    ~State() {
        if (cmd) vkFreeCommandBuffers(context.device(), context.commandPool(), 1, &cmd);
    }

    // As luz render checks its image before work (render/output/image_fit.h): the window's scene pass and
    // the reflection pass's raster are held at once, two sets of raster targets. A window too large
    // for the device is refused naming the largest size that fits, not
    // VK_ERROR_OUT_OF_DEVICE_MEMORY after the meshing and form factors.
    static PatchMesh fitThenMesh(vk::Context& context, VkExtent2D extent, const Scene& scene, const RenderOptions& o) {
        checkImageFits(context, extent.width, extent.height, 2);
        return meshScene(scene, meshing(o));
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
        resetTracing();  // the direct light's emitters are the trace scene's: made again, scaled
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
            resetTracing();  // the tracers refer to the trace scene, whose geometry changes
            info.elements = shownMesh().size();
        } else {
            scenePass.updateRadiance(rasterMesh);
            traceRadianceStale = true;
        }
        exposureStale = true;
    }

    // The ray pass's options, as luz render's: both tracers are made able to shade the direct
    // light (--direct pixel) and switched to it once the solve is done (setDirectPixel), so the
    // L key needs no new accelerator.
    TraceOptions traceOptions() const {
        TraceOptions trace;
        trace.maxDepth = options.maxDepth;
        trace.minWeight = options.minWeight;
        trace.accel = options.accel;
        trace.sky = sky;  // rays that leave the scene see the sky, as in luz render
        trace.directPixel = true;
        trace.lightSamples = options.lightSamples ? options.lightSamples : TraceOptions::kDefaultLightSamples;
        return trace;
    }

    // The trace scene's corner radiance: the solution shown (vertexB, vertexH), or with `direct`
    // that solution without its direct light, over the same mesh.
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
        return radianceFromRadiosity(vertexRadiosity(mesh, R));
    }

    // The trace scene's corner radiance for `direct` (traceRadiance), made once per solution: the
    // camera switches between the two at every stop and start.
    const std::vector<glm::vec3>& traceCorners(bool direct) {
        std::optional<std::vector<glm::vec3>>& cached = direct ? cornersDirect : cornersPatch;
        if (!cached) {
            std::vector<glm::dvec3> textured;
            const std::vector<glm::vec3> radiance = traceRadiance(direct, textured);
            TraceScene fresh = makeTraceScene(scene.materials, shownMesh(), radiance);
            addTraceTextures(fresh, scene, shownMesh(), textured);
            cached = std::move(fresh.cornerRadiance);
        }
        return *cached;
    }

    // The trace scene for the shown mesh, its emitters scaled by the light sliders (the direct
    // light's shadow rays sample them), with `direct`'s radiance.
    void makeTraceSceneNow(bool direct) {
        std::vector<glm::dvec3> textured;
        const std::vector<glm::vec3> radiance = traceRadiance(false, textured);
        traceScene = makeTraceScene(scene, shownMesh(), radiance);
        addTraceTextures(*traceScene, scene, shownMesh(), textured);
        traceScene->lights = scene.lights;  // punctual-light highlights, as in luz render
        for (size_t m = 0; m < emissionScale.size() && m < traceScene->materials.size(); ++m)
            traceScene->materials[m].emittedRadiance *= emissionScale[m];
        cornersPatch = traceScene->cornerRadiance;
        if (direct) traceScene->cornerRadiance = traceCorners(true);
    }

    // Drops the trace scene and what was built on it (a new mesh, or new emitter strengths).
    void resetTracing() {
        deviceRays.reset();
        hostTrees.reset();
        rayTracer.reset();
        cpuTracer.reset();
        traceScene.reset();
        cornersPatch.reset(), cornersDirect.reset();
    }

    void recreate() {
        rayRaster.reset();
        passComplete = false, deviceTargetCurrent = hostTargetCurrent = false;
        window.waitWhileMinimised();
        swapchain.recreate(window.framebufferSize());
        scenePass.resize(swapchain.extent());
        presentPass.setSource(scenePass.colorView());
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
        // The ray pass may have traced only part of this view's trees (its budget): all of them
        // for the screenshot, --direct pixel's diffuse ones too once the solve is done.
        // The last frame may have drawn the plain scene pass (a moving camera with nothing
        // specular in view): the raster and its visibility buffer are made again for the camera.
        const bool allPixels = directShown && controls.directPixel;
        const bool traced = (controls.reflections && traceHasSpecular) || allPixels;
        const bool changed = passViewChanged || lastRayClip != clipFromWorldNow();
        if (traced && cpuTracer && !rayOnGpu) {
            const VkExtent2D e = scenePass.extent();
            if (!rayRaster || rayRaster->width() != e.width || rayRaster->height() != e.height)
                rayRaster = std::make_unique<GouraudRaster>(context, e.width, e.height);
            ImageRGB image = rayRaster->render(rasterMesh, camera.camera(), scene.bounds.diagonal());
            hostRays.run(*cpuTracer, image, rayRaster->visibility(), camera.camera(), changed, allPixels, true);
            // The pass's cache is this image's now, the target not: the next frame draws it again.
            passViewChanged = false, hostTargetCurrent = false, passComplete = false;
            return image;
        }
        if (traced && deviceRays && rayTracer) {
            context.submitAndWait("view ray pass (complete)", [&](VkCommandBuffer c) {
                const VkExtent2D e = scenePass.extent();
                scenePass.recordWithVisibility(c, clipFromWorldNow());
                deviceRays->record(c, *rayTracer, scenePass.visibilityBuffer(), scenePass.colorImage(),
                                   scenePass.colorView(), e.width, e.height, camera.camera(), changed, true, allPixels);
            });
            passViewChanged = false;
            deviceTargetCurrent = allPixels;
        }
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
                   s_->scene.source.string().c_str(), s_->mesh.size(), options.hemicube, solverName(options.solver),
                   s_->swapchain.extent().width, s_->swapchain.extent().height, s_->context.report().name.c_str(),
                   s_->swapchain.presentMode() == VK_PRESENT_MODE_FIFO_KHR ? "vsync" : "no vsync"));
}

Viewer::~Viewer() = default;

void Viewer::setReflections(bool on) { s_->controls.reflections = on; }

bool Viewer::reflections() const { return s_->controls.reflections; }

void Viewer::setDirectPixel(bool on) { s_->controls.directPixel = on; }

double Viewer::directProgress() const { return s_->info.directProgress; }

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
            s.vertexB = vertexRadiosity(s.mesh, s.solver.radiosity());
            s.vertexH = texturedVertexIrradiance(s.mesh, s.solver.radiosity(), s.emissionScale);
            TexturePack textures = std::move(s.rasterMesh.textures);  // packed once, at the start
            s.rasterMesh = makeRasterMesh(s.scene, s.mesh, s.vertexB, s.vertexH, false);
            s.rasterMesh.background = s.sky;  // pixels that see no surface see the sky
            s.rasterMesh.textures = std::move(textures);
            s.traceRadianceStale = true;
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
        // The ray pass runs for the reflections, and for --direct pixel once the solve is done.
        const bool solveDoneNow = s.elements ? s.elements->done() : s.solver.done();
        const bool directActive = s.controls.directPixel && solveDoneNow;
        const bool rayPass = s.controls.reflections || directActive;
        bool deviceRays = false;  // the device pass has something to trace this frame (below)
        const glm::mat4 clip = s.clipFromWorldNow();
        s.info.solveDone = solveDoneNow;
        s.info.directProgress = 0.0;
        // What the ray pass took this frame (the next frame's solve slice follows it): the CPU
        // twin's wall time here, the device pass's timestamps after the fence.
        s.info.rayPassMs = 0.0;
        bool rayViewChanged = false, allPixels = false;
        bool keepScene = false;  // the scene target already shows this frame's image (the ray pass, complete)
        bool hostTrees = false;  // the CPU twin's trees go into the target this frame
        if (rayPass) {
            t0 = Clock::now();
            // --direct pixel's image only at rest (the camera where the last ray pass left it,
            // the same solution): a moving camera shows the radiosity, its mirrors and glass
            // traced with it (--direct patch's trees, a fifth of the cost on mirror_glass).
            const bool cameraMoved = clip != s.lastRayClip;
            const bool directNow = directActive && !cameraMoved && !s.traceRadianceStale;
            if (s.traceRadianceStale) s.cornersPatch.reset(), s.cornersDirect.reset();  // a new solution
            const bool radianceStale = s.traceRadianceStale || directNow != s.directShown;
            if (!s.traceScene) {
                s.makeTraceSceneNow(directNow);
            } else if (radianceStale) {  // the same geometry: only the corner radiance changes
                s.traceScene->cornerRadiance = s.traceCorners(directNow);
                if (s.rayTracer) s.rayTracer->updateRadiance();
            }
            if (radianceStale) s.rayViewChanged = true;
            s.traceRadianceStale = false;
            s.directShown = directNow;
            const TraceOptions trace = s.traceOptions();
            s.traceHasSpecular = std::any_of(s.traceScene->materials.begin(), s.traceScene->materials.end(),
                                             [](const Material& m) { return m.specular(); });
            if (s.rayOnGpu && !s.rayTracer) s.rayTracer = std::make_unique<GpuWhittedTracer>(s.context, *s.traceScene, trace);
            if (!s.rayOnGpu && !s.cpuTracer) s.cpuTracer = std::make_unique<WhittedTracer>(*s.traceScene, trace);
            if (s.rayTracer) s.rayTracer->setDirectPixel(directNow);
            if (s.cpuTracer) s.cpuTracer->setDirectPixel(directNow);
            s.stages.push_back({"trace scene update (CPU)", msSince(t0)});
            // A camera at rest (the same view and solution as the last ray pass): every pixel's
            // direct light, a budgeted share a frame.
            rayViewChanged = s.rayViewChanged || cameraMoved;
            allPixels = directNow;
            s.rayViewChanged = false;
            s.lastRayClip = clip;
            // Either pass runs only where it has something to trace: a scene without specular
            // surfaces draws the plain scene pass while the camera moves, reflections on or not.
            const bool traceNeeded = (s.controls.reflections && s.traceHasSpecular) || allPixels;
            deviceRays = s.rayOnGpu && traceNeeded;
            if (s.rayOnGpu && !traceNeeded) s.passComplete = false;  // the plain scene pass draws the target
            if (deviceRays && !s.deviceRays) {
                s.deviceRays = std::make_unique<DeviceRayPass>(s.context, *s.traceScene);
                s.deviceRays->fixStride(o.rayStride);
            }
            // Changes while no pass ran reach the next one that runs (its cache is behind the view).
            s.passViewChanged = s.passViewChanged || rayViewChanged;
            const bool hostNeeded = !s.rayOnGpu && traceNeeded;
            if (!s.rayOnGpu && !hostNeeded) s.passComplete = false;
            keepScene = traceNeeded && !s.passViewChanged && s.passComplete && s.passCompleteAllPixels == allPixels;
            if (hostNeeded && !keepScene) {
                // The CPU twin traces on the host from the scene pass's own visibility buffer, read
                // back, and its trees reach the scene target through the composite step
                // (DeviceRayPass::recordHostTrees): only what changed, not the whole image. (The
                // separate raster and the readback and upload of the image took 55-100 ms of a
                // 1280 x 720 frame on lavapipe, docs/view.md.)
                const auto tRays = Clock::now();
                const VkExtent2D e = s.scenePass.extent();
                if (!s.hostTrees) s.hostTrees = std::make_unique<DeviceRayPass>(s.context, *s.traceScene, true);
                const bool redraw = s.passViewChanged || !s.hostTargetCurrent;
                if (redraw) {
                    t0 = Clock::now();
                    s.context.submitAndWait("view raster + visibility for the CPU ray pass", [&](VkCommandBuffer c) {
                        s.scenePass.recordWithVisibility(c, clip);
                        s.scenePass.recordVisibilityReadback(c);
                    });
                    s.stages.push_back({"raster + visibility readback (wall)", msSince(t0)});
                }
                t0 = Clock::now();
                const ReflectionPassStats pass =
                    s.hostRays.runList(*s.cpuTracer, s.scenePass.visibilityReadback(), e.width, e.height, s.camera.camera(),
                                       s.passViewChanged, allPixels, !redraw, s.hostPixels, s.hostRadiance);
                s.passViewChanged = false;
                s.hostTargetCurrent = true;
                hostTrees = true;
                s.passComplete = !allPixels || s.hostRays.progress() >= 1.0;  // specular pixels: all, every run
                s.passCompleteAllPixels = allPixels;
                s.stages.push_back({"ray pass (CPU)", msSince(t0)});
                s.info.rayPassMs = msSince(tRays);
                s.info.rayPixels = pass.tracedPixels;
            }
            if (hostNeeded) s.info.directProgress = allPixels ? s.hostRays.progress() : 0.0;
        }
        const bool wantExposure = s.controls.autoExposure && s.exposureStale && !keepScene &&
                                  std::chrono::duration<double>(Clock::now() - s.lastExposure).count() > 0.25;

        const auto tRecord = Clock::now();
        VK_CHECK(vkResetCommandBuffer(s.cmd, 0));
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VK_CHECK(vkBeginCommandBuffer(s.cmd, &begin));
        s.frameTimer.reset(s.cmd);
        if (keepScene) {
            // Nothing to draw: the composite of the last frame is this view's, whole.
        } else if (hostTrees) {
            // The target holds this view's raster (drawn above, or in an earlier frame at rest).
            const VkExtent2D e = s.scenePass.extent();
            const uint32_t scope = s.frameTimer.begin(s.cmd, "host trees into the target (GPU)");
            s.hostTrees->recordHostTrees(s.cmd, s.scenePass.visibilityBuffer(), s.scenePass.colorImage(),
                                         s.scenePass.colorView(), e.width, e.height, s.hostPixels, s.hostRadiance);
            s.frameTimer.end(s.cmd, scope);
            if (wantExposure) s.scenePass.recordReadback(s.cmd);
        } else if (deviceRays) {
            const VkExtent2D e = s.scenePass.extent();
            // At rest the target keeps the last frame's composite and gets only the new trees.
            const bool onlyNew = allPixels && s.deviceTargetCurrent && !s.passViewChanged;
            uint32_t scope = 0;
            if (!onlyNew) {
                scope = s.frameTimer.begin(s.cmd, "scene raster + visibility (GPU)");
                s.scenePass.recordWithVisibility(s.cmd, s.clipFromWorldNow());
                s.frameTimer.end(s.cmd, scope);
            }
            scope = s.frameTimer.begin(s.cmd, "ray pass (GPU)");
            s.deviceRays->record(s.cmd, *s.rayTracer, s.scenePass.visibilityBuffer(), s.scenePass.colorImage(),
                                 s.scenePass.colorView(), e.width, e.height, s.camera.camera(), s.passViewChanged, false,
                                 allPixels, onlyNew);
            s.passViewChanged = false;
            s.deviceTargetCurrent = allPixels;
            s.frameTimer.end(s.cmd, scope);
            if (wantExposure) s.scenePass.recordReadback(s.cmd);
        } else {
            s.deviceTargetCurrent = s.hostTargetCurrent = false;
            const uint32_t scope = s.frameTimer.begin(s.cmd, "scene raster (GPU)");
            s.scenePass.record(s.cmd, s.clipFromWorldNow(), s.controls.wireframe, wire);
            s.frameTimer.end(s.cmd, scope);
            if (wantExposure) s.scenePass.recordReadback(s.cmd);
        }
        VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        pass.renderPass = s.swapchain.renderPass();
        pass.framebuffer = s.swapchain.framebuffer(imageIndex);
        pass.renderArea = {{0, 0}, s.swapchain.extent()};
        const uint32_t presentScope = s.frameTimer.begin(s.cmd, "tone map (GPU)");
        vkCmdBeginRenderPass(s.cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
        s.presentPass.record(s.cmd, s.swapchain.extent(), s.controls.exposure());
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
        if (deviceRays && keepScene) s.info.directProgress = allPixels ? s.deviceRays->progress() : 0.0;
        if (deviceRays && !keepScene) {
            s.info.rayPixels = s.deviceRays->finished(rayGpuMs);
            s.info.directProgress = allPixels ? s.deviceRays->progress() : 0.0;
            s.passComplete = s.deviceRays->progress() >= 1.0;
            s.passCompleteAllPixels = allPixels;
            s.info.rayPassMs = std::max(rayGpuMs, 0.0);
            s.stages.push_back({"ray pass stride", double(s.deviceRays->stride())});
        }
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
    if (report.validationErrors > 0)
        throw Error(strf("%u Vulkan validation error(s) (printed above); no screenshot written", report.validationErrors));
    if (o.printCamera) std::printf("%s\n", s.renderCommandLine().c_str());
    if (!o.screenshot.empty()) s.screenshot(o.screenshot);
    return report;
}

}  // namespace luz::view
