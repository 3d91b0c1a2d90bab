// The composite of the two passes with the ray trees traced on the Vulkan device
// (raytrace/whitted_gpu): the Gouraud image, with every pixel whose visible triangle (from the
// raster pass's visibility buffer, kept on the device) is specular replaced by its ray tree.
#pragma once

#include <cstdint>
#include <span>

#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/raster/gouraud_raster.h"
#include "render/image.h"

namespace luz {

namespace vk {
class Context;
}
class GpuWhittedTracer;

// image: the raster pass's latest render() (its size). Stats as compositeReflectionsFromVisibility.
ReflectionPassStats compositeReflectionsGpu(vk::Context& context, ImageRGB& image, const GouraudRaster& raster,
                                            const TraceScene& scene, const Camera& camera, const TraceOptions& options);
// The same with a tracer built before (and kept across frames by luz view): seconds exclude its build.
// sample: the subpixel sample the raster pass last drew (GouraudRaster::draw). only: if not empty,
// a mask per pixel: the others are not traced and keep the raster's value (--refine-spp's pixels).
ReflectionPassStats compositeReflectionsGpu(GpuWhittedTracer& tracer, ImageRGB& image, const GouraudRaster& raster,
                                            const Camera& camera, PixelSample sample = {},
                                            std::span<const uint8_t> only = {});

}  // namespace luz
