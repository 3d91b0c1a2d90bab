// Reflection and transmission pixels composited over the Gouraud image.
#include "render/composite.h"

#include <chrono>
#include <vector>

#include <tbb/parallel_for.h>

namespace luz {

ReflectionPassStats compositeReflections(ImageRGB& image, const TraceScene& scene, const Camera& camera,
                                         const TraceOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    const WhittedTracer tracer(scene, options);
    ReflectionPassStats out;
    out.trace.buildSeconds = 0.0;
    // Per-row statistics, summed in row order afterwards: the result does not depend on threads.
    std::vector<TraceStats> rowStats(image.height);
    std::vector<size_t> rowPixels(image.height, 0);
    tbb::parallel_for(uint32_t(0), image.height, [&](uint32_t y) {
        for (uint32_t x = 0; x < image.width; ++x) {
            const Ray ray = primaryRay(camera, image.width, image.height, float(x) + 0.5f, float(y) + 0.5f);
            RayCounters counters;
            const RayHit hit = tracer.caster().closestHit(ray, counters);
            if (!hit.hit() || !scene.materials[scene.triangleMaterial[hit.triangle]].specular()) continue;
            image.set(x, y, tracer.traceRay(ray, &rowStats[y]));
            ++rowPixels[y];
        }
    });
    for (uint32_t y = 0; y < image.height; ++y) {
        out.trace += rowStats[y];
        out.specularPixels += rowPixels[y];
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace luz
