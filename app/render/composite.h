// The composite of the two passes (Wallace, Cohen, Greenberg 1987, "A Two-Pass Solution to the
// Rendering Equation"): the Gouraud radiosity image, with every pixel whose first visible surface
// is specular (k_r or k_t above zero) replaced by its Whitted ray tree, whose local term is the
// same interpolated radiosity. With TraceOptions::directPixel every visible pixel is traced (its
// direct light by shadow rays, raytrace/light/pixel_direct.h). This is the CPU twin: first hits come from the raster pass's
// visibility buffer (or, in compositeReflections, from primary rays).
#pragma once

#include <cstddef>
#include <span>

#include "raytrace/whitted_cpu.h"
#include "render/image.h"
#include "render/raster/subpixel.h"
#include "render/raster/visibility.h"

namespace luz {

struct ReflectionPassStats {
    size_t specularPixels = 0;  // traced pixels whose visible triangle is specular
    size_t tracedPixels = 0;    // every traced pixel (all visible ones with --direct pixel)
    TraceStats trace;
    double seconds = 0.0;
};

// First hits from primary rays cast from the eye.
ReflectionPassStats compositeReflections(ImageRGB& image, const TraceScene& scene, const Camera& camera,
                                         const TraceOptions& options);

// First hits from the visibility buffer (width x height samples, the image's size): the pixels whose
// visible triangle is specular are replaced; the primary rays are not cast (stats count them in
// primaryRays, not in rays).
// sample: where in each pixel the raster pass took the visibility buffer (GouraudRaster::draw's
// subpixel), which the primary rays pass through, the seed of the direct light's numbers and the
// part of the pixel's light samples it draws (PixelSample::count).
ReflectionPassStats compositeReflectionsFromVisibility(ImageRGB& image, std::span<const VisibilitySample> visibility,
                                                       const TraceScene& scene, const Camera& camera,
                                                       const TraceOptions& options, PixelSample sample = {});
// The same with a tracer built before (--spp: one accelerator for every subpixel sample); seconds
// exclude its build.
ReflectionPassStats compositeReflectionsFromVisibility(const WhittedTracer& tracer, ImageRGB& image,
                                                       std::span<const VisibilitySample> visibility,
                                                       const Camera& camera, PixelSample sample = {});

// The first hit a visibility sample stands for, on the primary ray through that pixel's centre
// (t from the barycentric point).
RayHit firstHitFromVisibility(const TraceScene& scene, const Ray& primary, const VisibilitySample& sample);

}  // namespace luz
