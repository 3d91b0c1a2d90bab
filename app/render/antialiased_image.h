// Antialiased pixels (--spp N): the view-dependent passes - the Gouraud raster pass with its
// visibility buffer, then the ray pass (direct light per pixel, the Whitted ray tree) - run once
// per subpixel sample of render/raster/subpixel.h with the projection shifted to that sample (as TAA
// jitter does: Yang, Nehab, Sander, Sitthi-amorn, Lawrence & Hoppe 2009, "Amortized
// Supersampling"), and the N images averaged in float: a box filter over the pixel's area, what a
// camera records. The radiosity solution is view-independent and is not touched. The same on both
// devices: only where the ray pass runs differs.
#pragma once

#include <cstdint>

#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/raster/gouraud_raster.h"
#include "render/image.h"

namespace luz {

namespace vk {
class Context;
}

struct AntialiasOptions {
    uint32_t samplesPerPixel = 1;       // N >= 1
    const TraceScene* trace = nullptr;  // the ray pass's scene; null: no ray pass (the raster image only)
    TraceOptions traceOptions;          // per subpixel sample (lightSamples included)
    bool rayPassOnDevice = false;       // shaders/whitted.comp, else the CPU twin
};

struct AntialiasedImage {
    ImageRGB image;                  // the mean of the samples; emitterMask: any sample sees an emitter
    ReflectionPassStats rays;        // summed over the samples (seconds: the ray pass's, tracer build included)
    double rasterSeconds = 0.0;      // wall seconds of the raster draws, all samples
    double gpuRasterSeconds = -1.0;  // their timestamp sum (-1: no timestamps)
    double extraSeconds = 0.0;       // wall seconds of samples 2..N (raster and ray pass): what --spp adds
};

// `raster` holds `mesh` already (GouraudRaster::upload) and is width x height.
AntialiasedImage renderAntialiased(vk::Context& context, GouraudRaster& raster, const Camera& camera,
                                   float sceneDiagonal, const AntialiasOptions& options);

}  // namespace luz
