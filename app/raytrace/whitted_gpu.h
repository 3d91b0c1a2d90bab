// Whitted ray tracing on the Vulkan device (Whitted 1980), the GPU twin of whitted_cpu: a compute
// shader (shaders/whitted.comp) walks each specular pixel's ray tree from the raster pass's
// visibility buffer over luz's own accelerators (lavapipe has no ray-tracing extensions): the BVH
// (Wald 2007) and the grid (Amanatides & Woo 1987) are built on the CPU and uploaded as built.
// Punctual lights (scene.lights) add the CPU twin's highlights behind shadow rays through the CPU's
// light buffers (Haines & Greenberg 1986; the BVH for directional lights), uploaded as built.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/accel.h"
#include "raytrace/light/pixel_direct.h"
#include "raytrace/light/shadow_rays.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/raster/subpixel.h"
#include "render/raster/visibility.h"
#include "scene/scene.h"
#include "shared/whitted_gpu.h"
#include "vk/buffer.h"
#include "vk/compute.h"

namespace luz {

namespace vk {
class Context;
}

// The deepest tree the shader supports (--max-depth); shaders/shared/whitted_gpu.h.
uint32_t gpuTracerMaxDepth();

struct GpuTraceResult {
    // Per pixel: rgb radiance of the ray tree, a = 1 where traced (visible triangle specular).
    std::vector<glm::vec4> radiance;
    size_t tracedPixels = 0;
    // primaryRays: traced pixels (their first hits come from the visibility buffer, not cast);
    // rays: rays cast on the device. traceSeconds: wall time of the dispatches' submissions
    // (recording, submission and fence waits included: what the pass costs a caller).
    TraceStats stats;
    double submitSeconds = 0.0;  // = stats.traceSeconds
    double gpuSeconds = -1.0;    // sum of the dispatches' timestamp scopes (-1: no timestamps)
    double cpuSeconds = 0.0;     // the process's CPU time over submitSeconds (lavapipe runs on host threads)
    double callSeconds = 0.0;    // the whole trace() call: pixel list, buffers, dispatches, readback
};

class GpuWhittedTracer {
public:
    // Builds options.accel on the CPU (as the CPU twin does) and uploads the scene and the nodes;
    // with punctual lights, also their light buffers (and a BVH for directional lights).
    // Throws luz::Error when options.maxDepth exceeds gpuTracerMaxDepth() or the device lacks
    // shaderFloat64 (the watertight test's edge fallback and Fresnel are in double).
    GpuWhittedTracer(vk::Context& context, const TraceScene& scene, const TraceOptions& options);

    // Traces every pixel of a width x height visibility buffer (a device storage buffer of
    // VisibilitySample, as GouraudRaster::visibilityBuffer() holds it) whose triangle is specular.
    // hostVisibility: the same buffer read back (GouraudRaster::visibility()), from which the list
    // of specular pixels is made on the host (in pixel order; the shader reads the device copy).
    // sample: where in each pixel the visibility buffer was drawn (render/raster/subpixel.h), which the
    // primary rays pass through, and the seed of the direct light's numbers. only: if not empty, a
    // mask per pixel; the pixels it leaves out are not traced (--refine-spp's pixels).
    GpuTraceResult trace(const vk::Buffer& visibility, std::span<const VisibilitySample> hostVisibility, uint32_t width,
                         uint32_t height, const Camera& camera, PixelSample sample = {},
                         std::span<const uint8_t> only = {});

    // Records into `cmd` the ray trees of a pixel list made on the device (luz view's reflection
    // pass: view/rays/device_ray_pass): `list` holds pixel indices padded with kWhittedNoPixel to whole
    // groups, `indirect` the VkDispatchIndirectCommand over them; results go to `output` (a vec4
    // per list entry, a = 1 where traced). No host round trip and no counters; the caller waits on
    // its frame's fence before recording the next call (the set and parameters are reused).
    // sample: as trace()'s (the window's still-camera samples, view/still/subpixel_sum.h).
    void recordListed(VkCommandBuffer cmd, const vk::Buffer& visibility, const vk::Buffer& list, const vk::Buffer& indirect,
                      const vk::Buffer& output, uint32_t width, uint32_t height, const Camera& camera,
                      PixelSample sample = {});

    // Uploads the scene's cornerRadiance again (the same geometry, a new solution), so a caller that
    // traces many frames (luz view) keeps the accelerator and light buffers instead of rebuilding them.
    void updateRadiance();

    // As WhittedTracer::setDirectPixel: built with directPixel, `on` false traces --direct patch's
    // trees (specular pixels only) with the same buffers.
    void setDirectPixel(bool on) { directOn_ = on && options_.directPixel; }
    bool directPixel() const { return directOn_; }

    const TraceScene& scene() const { return scene_; }
    double buildSeconds() const { return buildSeconds_; }    // the accelerator (+ light buffers), on the CPU
    double uploadSeconds() const { return uploadSeconds_; }  // the scene and nodes, to the device

private:
    void uploadLights();
    shared::WhittedParams makeParams(const Camera& camera, uint32_t width, uint32_t height, PixelSample sample = {}) const;
    // The kernel's set: the tracer's buffers and a call's own.
    VkDescriptorSet makeSet(const vk::Buffer& visibility, const vk::Buffer& params, const vk::Buffer& output,
                            const vk::Buffer& counters, const vk::Buffer& pixels);

    vk::Context& context_;
    TraceOptions options_;
    const TraceScene& scene_;
    uint32_t triangleCount_ = 0;
    float offsetScale_ = 1.0f;
    RayCaster caster_;
    vk::ComputeKernel kernel_;
    std::optional<ShadowTester> shadows_;  // only when the scene has punctual lights
    vk::Buffer corners_, triangles_, radiance_, materials_, nodes_, indices_;
    vk::Buffer lights_, lightCells_, lightEntries_, shadowNodes_, shadowIndices_;
    vk::Buffer texels_, textureRecords_, textureMaterials_, cornerUv_;  // textures (placeholders when none)
    vk::Buffer frameParams_, frameCounters_;  // recordListed's (host-visible parameters, a dummy counter)
    EmitterTable emitters_;                                              // --direct pixel only
    vk::Buffer emitterRanges_, emitterEntries_, triangleEmitter_;
    vk::Buffer emitterNodes_, emitterIndices_;  // the cosine rays' emitterBvh
    uint32_t emitterNodeCount_ = 0;             // its nodes; 0: the pass's closest hit instead
    vk::Buffer triangleShading_, shadingNormals_;  // shading normals (every triangle kWhittedFlat when none)
    double buildSeconds_ = 0.0, uploadSeconds_ = 0.0;
    bool directOn_ = options_.directPixel;  // unless setDirectPixel(false)
};

}  // namespace luz
