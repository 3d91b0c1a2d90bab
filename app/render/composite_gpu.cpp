// Ray trees from the GPU tracer composited over the Gouraud image.
#include "render/composite_gpu.h"

#include <chrono>
#include <string>

#include "core/error.h"
#include "raytrace/whitted_gpu.h"

namespace luz {

ReflectionPassStats compositeReflectionsGpu(vk::Context& context, ImageRGB& image, const GouraudRaster& raster,
                                            const TraceScene& scene, const Camera& camera, const TraceOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    GpuWhittedTracer tracer(context, scene, options);
    ReflectionPassStats out = compositeReflectionsGpu(tracer, image, raster, camera);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

ReflectionPassStats compositeReflectionsGpu(GpuWhittedTracer& tracer, ImageRGB& image, const GouraudRaster& raster,
                                            const Camera& camera, PixelSample sample, std::span<const uint8_t> only) {
    if (image.width != raster.width() || image.height != raster.height())
        throw Error("ray pass: a " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                    " image for a " + std::to_string(raster.width()) + " x " + std::to_string(raster.height()) +
                    " visibility buffer");
    const auto t0 = std::chrono::steady_clock::now();
    const GpuTraceResult traced = tracer.trace(raster.visibilityBuffer(), raster.visibility(), image.width, image.height, camera, sample, only);
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) {
            const glm::vec4& r = traced.radiance[size_t(y) * image.width + x];
            if (r.a > 0.5f) image.set(x, y, glm::vec3(r));
        }
    ReflectionPassStats out;
    out.tracedPixels = traced.tracedPixels;
    const TraceScene& scene = tracer.scene();
    for (const VisibilitySample& s : raster.visibility())
        if (s.hit() && s.triangle < scene.size() && scene.materials[scene.triangleMaterial[s.triangle]].specular())
            ++out.specularPixels;
    out.trace = traced.stats;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace luz
