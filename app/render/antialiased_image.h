// Antialiased pixels (--spp N): the view-dependent passes - the Gouraud raster pass with its
// visibility buffer, then the ray pass (direct light per pixel, the Whitted ray tree) - run once
// per subpixel sample of render/raster/subpixel.h with the projection shifted to that sample (as TAA
// jitter does: Yang, Nehab, Sander, Sitthi-amorn, Lawrence & Hoppe 2009, "Amortized
// Supersampling"), and the N images averaged in float: a box filter over the pixel's area, what a
// camera records. The radiosity solution is view-independent and is not touched. The same on both
// devices: only where the ray pass runs differs.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/adaptive_samples.h"
#include "render/composite.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/subpixel.h"
#include "render/image.h"

namespace luz {

namespace vk {
class Context;
}
class GpuWhittedTracer;

struct AntialiasOptions {
    uint32_t samplesPerPixel = 1;       // N >= 1
    const TraceScene* trace = nullptr;  // the ray pass's scene; null: no ray pass (the raster image only)
    TraceOptions traceOptions;          // per subpixel sample (lightSamples included)
    bool rayPassOnDevice = false;       // shaders/whitted.comp, else the CPU twin
    // --refine-spp: the pixels whose samples disagree sampled again (render/adaptive_samples.h);
    // with --direct pixel and two or more samples only (the ray pass then shades every pixel).
    RefineOptions refine;
};

struct AntialiasedImage {
    ImageRGB image;                  // the mean of the samples; emitterMask: any sample sees an emitter
    ReflectionPassStats rays;        // summed over the samples (seconds: the ray pass's, tracer build included)
    double rasterSeconds = 0.0;      // wall seconds of the raster draws, all samples
    double gpuRasterSeconds = -1.0;  // their timestamp sum (-1: no timestamps)
    double extraSeconds = 0.0;       // wall seconds of samples 2..N (raster and ray pass): what --spp adds
    RefineStats refined;             // --refine-spp: the pixels sampled again, and the seconds that took
};

// `raster` holds `mesh` already (GouraudRaster::upload) and is width x height.
AntialiasedImage renderAntialiased(vk::Context& context, GouraudRaster& raster, const Camera& camera,
                                   float sceneDiagonal, const AntialiasOptions& options);

// A pixel's --light-samples shared out over its subpixel samples: what each sample's tracer takes
// (at least one).
uint32_t lightSamplesPerSubpixelSample(uint32_t perPixel, uint32_t samplesPerPixel);

// The running sum of subpixel samples (radiance per pixel and channel, and the emitter mask ORed).
struct SampleSum {
    std::vector<float> rgb;
    std::vector<uint8_t> emitter;
    uint32_t width = 0, height = 0;
    bool keepRange = false;  // also keep each pixel's least and greatest sample (--refine-spp)
    SampleRange range;
    void reset(uint32_t w, uint32_t h) {
        width = w, height = h, rgb.assign(3 * size_t(w) * h, 0.0f), emitter.assign(size_t(w) * h, 0);
        if (keepRange) range.reset(size_t(w) * h);
    }
    // The box filter's mean of `count` samples, as renderAntialiased scales it.
    ImageRGB mean(uint32_t count) const;
};

// The view-dependent passes of `samples` (renderAntialiased's loop), each added into `sum` in
// order, with tracers made by the caller (one of them, or none for the raster image only):
// renderAntialiased's own samples, and those luz view's screenshot still lacks
// (view/still/subpixel_sum.h). `out` gets the passes' times and counts added.
// only: as compositeReflectionsGpu's (the device's ray pass only; the pixels it leaves out are the
// raster's).
void addSubpixelSamples(vk::Context& context, GouraudRaster& raster, const Camera& camera, float sceneDiagonal,
                        std::span<const PixelSample> samples, const WhittedTracer* cpuTracer,
                        GpuWhittedTracer* gpuTracer, SampleSum& sum, AntialiasedImage& out,
                        std::span<const uint8_t> only = {});

}  // namespace luz
