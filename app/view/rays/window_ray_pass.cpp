// luz view's ray pass as the frame loop sees it (see window_ray_pass.h).
#include "view/rays/window_ray_pass.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "raytrace/trace_textures.h"
#include "view/scene_pass.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz::view {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

WindowRayPass::WindowRayPass(vk::Context& context, const Scene& scene, const RenderOptions& options, bool onGpu,
                             glm::vec3 sky)
    : context_(context), scene_(scene), options_(options), onGpu_(onGpu), sky_(sky),
      samples_(subpixelSamples(std::max(options.spp, 1u))),
      refine_(RefineOptions{options.refineSpp.value_or(0), options.refineContrast}) {
    if (options.rayStride == 1) hostRays_.setBudgetMilliseconds(std::numeric_limits<double>::infinity());
}

// As luz render's: both tracers are made able to shade the direct light (--direct pixel) and
// switched to it while the view rests (setDirectPixel), so neither L nor a stop needs a new accelerator.
TraceOptions WindowRayPass::traceOptions() const {
    TraceOptions trace;
    trace.maxDepth = options_.maxDepth;
    trace.minWeight = options_.minWeight;
    trace.accel = options_.accel;
    trace.sky = sky_;  // rays that leave the scene see the sky, as in luz render
    trace.directPixel = true;
    // Per pixel, shared out over its --spp samples as luz render does.
    trace.lightSamples = lightSamplesPerSubpixelSample(
        options_.lightSamples ? options_.lightSamples : TraceOptions::kDefaultLightSamples, uint32_t(samples_.size()));
    return trace;
}

void WindowRayPass::reset() {
    deviceRays_.reset();
    hostTrees_.reset();
    gpuTracer_.reset();
    cpuTracer_.reset();
    refineTracer_.reset();
    refine_.reset();
    traceScene_.reset();
    cornersPatch_.reset(), cornersDirect_.reset();
    passComplete_ = deviceTargetCurrent_ = hostTargetCurrent_ = false;
    passViewChanged_ = sumStale_ = true;
}

void WindowRayPass::targetsRecreated() {
    passComplete_ = deviceTargetCurrent_ = hostTargetCurrent_ = false;
    passViewChanged_ = sumStale_ = true;
    if (deviceRays_) deviceRays_->targetsRecreated();
    if (hostTrees_) hostTrees_->targetsRecreated();
    if (sum_) sum_->targetsRecreated();
    refine_.reset();
}

void WindowRayPass::advanceSample(const RayFrameInputs& in, bool directNow, bool cameraMoved, VkExtent2D extent,
                                  RayFrame& out) {
    const bool antialias = samples_.size() > 1 && !in.wireframe;
    const bool sameImage = antialias && !cameraMoved && !sumStale_ && in.reflections == sumReflections_ &&
                           directNow == sumDirect_ && in.wireframe == sumWireframe_;
    sumStale_ = false;
    sumReflections_ = in.reflections, sumDirect_ = directNow, sumWireframe_ = in.wireframe;
    sumPending_ = false;
    if (!sameImage) {
        if (sample_ != 0) passViewChanged_ = true;  // the target was drawn at another sample
        sample_ = summed_ = 0;
        targetWhole_ = false;
        refine_.reset();
    } else if (targetWhole_ && summed_ == sample_) {
        // The target holds sample_ whole: summed before anything is drawn this frame, then the
        // next sample is drawn and traced from its own raster (a new view for the passes).
        sumPending_ = true, sumFirst_ = summed_ == 0;
        ++summed_;
        if (sample_ + 1 < samples_.size()) {
            ++sample_;
            targetWhole_ = false;
            passViewChanged_ = true;
        }
    }
    out.rasterClip = jitteredClipFromWorld(in.clip, samples_[sample_].offset, extent.width, extent.height);
    out.summed = summed_;
}

RayFrame WindowRayPass::plainFrame(RayFrame out) {
    passComplete_ = false;  // the plain scene pass draws the target
    if (samples_.size() > 1 && summed_ == samples_.size()) {
        out.draw = RayFrame::Draw::keep;  // every sample summed: nothing more to draw
        return out;
    }
    targetWhole_ = true;  // once this frame's draw is done
    return out;
}

void WindowRayPass::recordPendingSum(VkCommandBuffer cmd, ScenePass& scenePass) {
    if (!sumPending_) return;
    if (!sum_) sum_ = std::make_unique<SubpixelSum>(context_, scenePass.extent());
    sum_->recordAdd(cmd, scenePass, sumFirst_);
    sumPending_ = false;
}

bool WindowRayPass::refining(bool directNow) const {
    return directNow && refine_.applies(uint32_t(samples_.size())) && summed_ == samples_.size() && sum_ &&
           sumDirect_ && !sumWireframe_;
}

const WhittedTracer& WindowRayPass::refineTracer() {
    if (cpuTracer_) return *cpuTracer_;
    if (!refineTracer_) {
        refineTracer_ = std::make_unique<WhittedTracer>(*traceScene_, traceOptions());
        refineTracer_->setDirectPixel(true);
    }
    return *refineTracer_;
}

SampleRange WindowRayPass::readRange(ScenePass& scenePass, uint32_t count) {
    SampleRange range;
    context_.submitAndWait("view readback (least samples)", [&](VkCommandBuffer c) { scenePass.recordReadback(c, sum_->loImage()); });
    range.lo = scenePass.readback().rgb;
    context_.submitAndWait("view readback (greatest samples)", [&](VkCommandBuffer c) { scenePass.recordReadback(c, sum_->hiImage()); });
    range.hi = scenePass.readback().rgb;
    range.count = count;
    return range;
}

void WindowRayPass::advanceRefinement(const RayFrameInputs& in, ScenePass& scenePass, FrameStages& stages) {
    const uint32_t n = uint32_t(samples_.size());
    auto t0 = Clock::now();
    if (!refine_.started()) {
        // luz render's mean (sum times 1 / N, in float) and range: the same pixels picked.
        context_.submitAndWait("view readback (sample sum)", [&](VkCommandBuffer c) { scenePass.recordReadback(c, sum_->image()); });
        ImageRGB mean = scenePass.readback(1.0f / float(n));
        refine_.begin(std::move(mean), readRange(scenePass, n));
        stages.emplace_back("refinement pick (CPU)", msSince(t0));
        t0 = Clock::now();
    }
    const double budget = options_.rayStride == 1 ? std::numeric_limits<double>::infinity() : HostRayPass::kBudgetMilliseconds;
    if (refine_.advance(refineTracer(), in.camera, budget)) sum_->replace(refine_.image(), n);  // shown as sum / N
    stages.emplace_back("refinement (CPU)", msSince(t0));
}

const std::vector<glm::vec3>& WindowRayPass::corners(bool direct, const PatchMesh& shown, const TraceRadianceFn& radiance) {
    std::optional<std::vector<glm::vec3>>& cached = direct ? cornersDirect_ : cornersPatch_;
    if (!cached) {
        std::vector<glm::dvec3> textured;
        const std::vector<glm::vec3> vertexRadiance = radiance(direct, textured);
        TraceScene fresh = luz::makeTraceScene(scene_.materials, shown, vertexRadiance);
        addTraceTextures(fresh, scene_, shown, textured);
        cached = std::move(fresh.cornerRadiance);
    }
    return *cached;
}

// The trace scene for the shown mesh, its emitters scaled by the light sliders (the direct
// light's shadow rays sample them), with `direct`'s radiance.
void WindowRayPass::makeTraceScene(bool direct, const PatchMesh& shown, std::span<const float> emissionScale,
                                   const TraceRadianceFn& radiance) {
    std::vector<glm::dvec3> textured;
    const std::vector<glm::vec3> vertexRadiance = radiance(false, textured);
    traceScene_ = luz::makeTraceScene(scene_, shown, vertexRadiance);
    addTraceTextures(*traceScene_, scene_, shown, textured);
    traceScene_->lights = scene_.lights;  // punctual-light highlights, as in luz render
    for (size_t m = 0; m < emissionScale.size() && m < traceScene_->materials.size(); ++m)
        traceScene_->materials[m].emittedRadiance *= emissionScale[m];
    cornersPatch_ = traceScene_->cornerRadiance;
    if (direct) traceScene_->cornerRadiance = corners(true, shown, radiance);
    traceHasSpecular_ = std::any_of(traceScene_->materials.begin(), traceScene_->materials.end(),
                                    [](const Material& m) { return m.specular(); });
}

RayFrame WindowRayPass::prepare(const RayFrameInputs& in, const PatchMesh& shown, std::span<const float> emissionScale,
                                const TraceRadianceFn& radiance, ScenePass& scenePass, FrameStages& stages) {
    RayFrame out;
    passMs_ = 0.0, directProgress_ = 0.0;
    // --direct pixel's image only at rest (the camera where the last frame left it, the same
    // solution): a moving camera shows the radiosity, its mirrors and glass traced with it
    // (--direct patch's trees, a fifth of the cost on mirror_glass). A move while no pass ran
    // reaches the next one that runs (its cache is behind the view).
    const bool cameraMoved = in.clip != lastClip_;
    lastClip_ = in.clip;
    passViewChanged_ = passViewChanged_ || cameraMoved;
    const bool directNow = in.directActive && !cameraMoved && !solutionStale_;
    const VkExtent2D e = scenePass.extent();
    advanceSample(in, directNow, cameraMoved, e, out);
    const PixelSample sample = samples_[sample_];
    if (!in.reflections && !in.directActive) return plainFrame(out);
    auto t0 = Clock::now();
    if (solutionStale_) cornersPatch_.reset(), cornersDirect_.reset();
    const bool radianceStale = solutionStale_ || directNow != directShown_;
    if (!traceScene_) {
        makeTraceScene(directNow, shown, emissionScale, radiance);
    } else if (radianceStale) {  // the same geometry: only the corner radiance changes
        traceScene_->cornerRadiance = corners(directNow, shown, radiance);
        if (gpuTracer_) gpuTracer_->updateRadiance();
    }
    solutionStale_ = false;
    directShown_ = directNow;
    const TraceOptions trace = traceOptions();
    if (onGpu_ && !gpuTracer_) gpuTracer_ = std::make_unique<GpuWhittedTracer>(context_, *traceScene_, trace);
    if (!onGpu_ && !cpuTracer_) cpuTracer_ = std::make_unique<WhittedTracer>(*traceScene_, trace);
    if (gpuTracer_) gpuTracer_->setDirectPixel(directNow);
    if (cpuTracer_) cpuTracer_->setDirectPixel(directNow);
    stages.emplace_back("trace scene update (CPU)", msSince(t0));
    passViewChanged_ = passViewChanged_ || radianceStale;
    // A camera at rest: every pixel's direct light, a budgeted share a frame. Either pass runs
    // only where it has something to trace: a scene without specular surfaces draws the plain
    // scene pass while the camera moves, reflections on or not.
    out.allPixels = directNow;
    const bool traceNeeded = (in.reflections && traceHasSpecular_) || out.allPixels;
    if (!traceNeeded) return plainFrame(out);
    if (refining(directNow)) {
        // Every sample summed (the last one in an earlier frame's commands, so the sum can be read
        // back now): the target is not drawn again; the window shows the sum, refined once done.
        out.draw = RayFrame::Draw::keep;
        if (!sumPending_ && !refine_.done()) advanceRefinement(in, scenePass, stages);
        directProgress_ = 1.0;
        return out;
    }
    if (passComplete_ && !passViewChanged_ && passCompleteAllPixels_ == out.allPixels) {
        out.draw = RayFrame::Draw::keep;
        directProgress_ = out.allPixels ? (onGpu_ ? deviceRays_->progress() : hostRays_.progress()) : 0.0;
        return out;
    }
    if (onGpu_) {
        if (!deviceRays_) {
            deviceRays_ = std::make_unique<DeviceRayPass>(context_, *traceScene_);
            deviceRays_->fixStride(options_.rayStride);
        }
        out.draw = RayFrame::Draw::device;
        out.onlyNew = out.allPixels && deviceTargetCurrent_ && !passViewChanged_;
        return out;
    }
    // The CPU twin traces on the host from the scene pass's own visibility buffer, read back, and
    // its trees reach the scene target through the composite step (DeviceRayPass::recordHostTrees):
    // only what changed, not the whole image. (A separate raster with the readback and upload of
    // the image took 55-100 ms of a 1280 x 720 frame on lavapipe, docs/view.md.)
    const auto tRays = Clock::now();
    if (!hostTrees_) hostTrees_ = std::make_unique<DeviceRayPass>(context_, *traceScene_, true);
    const bool redraw = passViewChanged_ || !hostTargetCurrent_;
    if (redraw) {
        t0 = Clock::now();
        context_.submitAndWait("view raster + visibility for the CPU ray pass", [&](VkCommandBuffer c) {
            recordPendingSum(c, scenePass);  // the last sample, before this raster replaces it
            scenePass.recordWithVisibility(c, out.rasterClip);
            scenePass.recordVisibilityReadback(c);
        });
        stages.emplace_back("raster + visibility readback (wall)", msSince(t0));
    }
    t0 = Clock::now();
    const ReflectionPassStats pass = hostRays_.runList(*cpuTracer_, scenePass.visibilityReadback(), e.width, e.height,
                                                       in.camera, passViewChanged_, out.allPixels, !redraw, hostPixels_,
                                                       hostRadiance_, sample);
    passViewChanged_ = false;
    hostTargetCurrent_ = true;
    passComplete_ = !out.allPixels || hostRays_.progress() >= 1.0;  // specular pixels: all, every run
    passCompleteAllPixels_ = out.allPixels;
    targetWhole_ = passComplete_;  // once this frame's trees are written
    stages.emplace_back("ray pass (CPU)", msSince(t0));
    passMs_ = msSince(tRays);
    pixels_ = pass.tracedPixels;
    directProgress_ = out.allPixels ? hostRays_.progress() : 0.0;
    out.draw = RayFrame::Draw::hostTrees;
    return out;
}

void WindowRayPass::record(VkCommandBuffer cmd, const RayFrame& frame, ScenePass& scenePass, const RayFrameInputs& in,
                           vk::GpuTimer& timer) {
    const VkExtent2D e = scenePass.extent();
    recordPendingSum(cmd, scenePass);  // the target's whole sample, before this frame draws into it
    if (frame.draw == RayFrame::Draw::plain) {
        deviceTargetCurrent_ = hostTargetCurrent_ = false;  // the caller draws the plain scene pass
    } else if (frame.draw == RayFrame::Draw::hostTrees) {
        // The target holds this view's raster (drawn in prepare, or in an earlier frame at rest).
        const uint32_t scope = timer.begin(cmd, "host trees into the target (GPU)");
        hostTrees_->recordHostTrees(cmd, scenePass.visibilityBuffer(), scenePass.colorImage(), scenePass.colorView(),
                                    e.width, e.height, hostPixels_, hostRadiance_);
        timer.end(cmd, scope);
    } else if (frame.draw == RayFrame::Draw::device) {
        // At rest the target keeps the last frame's composite and gets only the new trees.
        if (!frame.onlyNew) {
            const uint32_t scope = timer.begin(cmd, "scene raster + visibility (GPU)");
            scenePass.recordWithVisibility(cmd, frame.rasterClip);
            timer.end(cmd, scope);
        }
        const uint32_t scope = timer.begin(cmd, "ray pass (GPU)");
        deviceRays_->record(cmd, *gpuTracer_, scenePass.visibilityBuffer(), scenePass.colorImage(), scenePass.colorView(),
                            e.width, e.height, in.camera, passViewChanged_, false, frame.allPixels, frame.onlyNew,
                            samples_[sample_]);
        timer.end(cmd, scope);
        passViewChanged_ = false;
        deviceTargetCurrent_ = frame.allPixels;
    }
}

void WindowRayPass::finished(const RayFrame& frame, double rayGpuMs, FrameStages& stages) {
    if (frame.draw != RayFrame::Draw::device) return;
    pixels_ = deviceRays_->finished(rayGpuMs);
    directProgress_ = frame.allPixels ? deviceRays_->progress() : 0.0;
    passComplete_ = deviceRays_->progress() >= 1.0;
    passCompleteAllPixels_ = frame.allPixels;
    targetWhole_ = passComplete_;
    passMs_ = std::max(rayGpuMs, 0.0);
    stages.emplace_back("ray pass stride", double(deviceRays_->stride()));
}

std::optional<ImageRGB> WindowRayPass::complete(const RayFrameInputs& in, const RasterMesh& rasterMesh,
                                                float sceneDiagonal, ScenePass& scenePass) {
    // The ray pass may have traced only part of this view's trees (its budget): all of them, in
    // the mode the last frame showed. The last frame may have drawn the plain scene pass (a moving
    // camera with nothing specular in view): the raster and its visibility are made again.
    const bool allPixels = directShown_ && in.directActive;
    const bool traced = (in.reflections && traceHasSpecular_) || allPixels;
    const bool changed = passViewChanged_ || lastClip_ != in.clip;
    if (samples_.size() > 1 && !in.wireframe) {
        const bool direct = sumDirect_ && in.directActive;  // the mode the last frame showed
        return completeSamples(in, rasterMesh, sceneDiagonal, scenePass, (in.reflections && traceHasSpecular_) || direct);
    }
    if (!traced) return std::nullopt;
    if (cpuTracer_ && !onGpu_) {
        const VkExtent2D e = scenePass.extent();
        if (!screenshotRaster_ || screenshotRaster_->width() != e.width || screenshotRaster_->height() != e.height)
            screenshotRaster_ = std::make_unique<GouraudRaster>(context_, e.width, e.height);
        ImageRGB image = screenshotRaster_->render(rasterMesh, in.camera, sceneDiagonal);
        hostRays_.run(*cpuTracer_, image, screenshotRaster_->visibility(), in.camera, changed, allPixels, true);
        // The pass's cache is this image's now, the target not: the next frame draws it again.
        passViewChanged_ = false, hostTargetCurrent_ = false, passComplete_ = false;
        return image;
    }
    if (deviceRays_ && gpuTracer_) {
        context_.submitAndWait("view ray pass (complete)", [&](VkCommandBuffer c) {
            const VkExtent2D e = scenePass.extent();
            scenePass.recordWithVisibility(c, in.clip);
            deviceRays_->record(c, *gpuTracer_, scenePass.visibilityBuffer(), scenePass.colorImage(),
                                scenePass.colorView(), e.width, e.height, in.camera, changed, true, allPixels);
        });
        passViewChanged_ = false;
        deviceTargetCurrent_ = allPixels;
    }
    return std::nullopt;  // the target holds it: the caller reads it back
}

ImageRGB WindowRayPass::completeSamples(const RayFrameInputs& in, const RasterMesh& rasterMesh, float sceneDiagonal,
                                        ScenePass& scenePass, bool traced) {
    const VkExtent2D e = scenePass.extent();
    const uint32_t n = uint32_t(samples_.size());
    SampleSum sum;
    sum.reset(e.width, e.height);
    // The samples the frames summed, if they are of this very image (nothing changed since the
    // last frame's plan), read back as they stand: luz render's running sum after as many.
    uint32_t first = 0;
    const bool current = lastClip_ == in.clip && !sumStale_ && in.reflections == sumReflections_ &&
                         in.wireframe == sumWireframe_;
    // --refine-spp, in the direct mode the last frame showed: luz render's refinement after the sum.
    const bool refine = traced && sumDirect_ && in.directActive && refine_.applies(n);
    if (refine && current && refine_.done()) return refine_.image();  // the frames did it all
    sum.keepRange = refine;
    if (current && summed_ > 0 && sum_ && !refine_.done()) {
        context_.submitAndWait("view readback (sample sum)", [&](VkCommandBuffer c) { scenePass.recordReadback(c, sum_->image()); });
        const ImageRGB sofar = scenePass.readback();
        sum.rgb = sofar.rgb;
        sum.emitter = sofar.emitterMask;
        if (refine) sum.range = readRange(scenePass, summed_);
        first = summed_;
    }
    // The rest by luz render's own loop (render/antialiased_image.h) on this pass's tracers, in
    // the mode the last frame showed.
    if (first < n) {
        if (!screenshotRaster_ || screenshotRaster_->width() != e.width || screenshotRaster_->height() != e.height)
            screenshotRaster_ = std::make_unique<GouraudRaster>(context_, e.width, e.height);
        screenshotRaster_->upload(rasterMesh);
        AntialiasedImage passes;
        addSubpixelSamples(context_, *screenshotRaster_, in.camera, sceneDiagonal,
                           std::span<const PixelSample>(samples_).subspan(first), traced ? cpuTracer_.get() : nullptr,
                           traced ? gpuTracer_.get() : nullptr, sum, passes);
    }
    if (!refine) return sum.mean(n);
    StillRefinement all(RefineOptions{options_.refineSpp.value_or(0), options_.refineContrast});
    all.begin(sum.mean(n), sum.range);
    all.advance(refineTracer(), in.camera, std::numeric_limits<double>::infinity());
    return all.image();
}

}  // namespace luz::view
