// Reflection and transmission pixels composited over the Gouraud image.
#include "render/composite.h"

#include <chrono>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/error.h"

namespace luz {

ReflectionPassStats compositeReflections(ImageRGB& image, const TraceScene& scene, const Camera& camera,
                                         const TraceOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    const WhittedTracer tracer(scene, options);
    ReflectionPassStats out;
    out.trace.buildSeconds = 0.0;
    // Per-row statistics, summed in row order afterwards: the result does not depend on threads.
    std::vector<TraceStats> rowStats(image.height);
    std::vector<size_t> rowPixels(image.height, 0), rowSpecular(image.height, 0);
    tbb::parallel_for(uint32_t(0), image.height, [&](uint32_t y) {
        for (uint32_t x = 0; x < image.width; ++x) {
            const Ray ray = primaryRay(camera, image.width, image.height, float(x) + 0.5f, float(y) + 0.5f);
            RayCounters counters;
            const RayHit hit = tracer.caster().closestHit(ray, counters);
            if (!hit.hit() || !tracer.traces(hit.triangle)) continue;
            image.set(x, y, tracer.traceRay(ray, &rowStats[y], nullptr, y * image.width + x));
            ++rowPixels[y];
            if (scene.materials[scene.triangleMaterial[hit.triangle]].specular()) ++rowSpecular[y];
        }
    });
    for (uint32_t y = 0; y < image.height; ++y) {
        out.trace += rowStats[y];
        out.tracedPixels += rowPixels[y];
        out.specularPixels += rowSpecular[y];
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

RayHit firstHitFromVisibility(const TraceScene& scene, const Ray& primary, const VisibilitySample& sample) {
    RayHit hit;
    hit.triangle = sample.triangle;
    hit.u = sample.u;
    hit.v = sample.v;
    const TriangleSoup& soup = scene.triangles;
    const glm::vec3 point = (1.0f - sample.u - sample.v) * soup.corner(sample.triangle, 0) +
                            sample.u * soup.corner(sample.triangle, 1) + sample.v * soup.corner(sample.triangle, 2);
    hit.t = glm::dot(point - primary.origin, primary.dir) / glm::dot(primary.dir, primary.dir);
    return hit;
}

ReflectionPassStats compositeReflectionsFromVisibility(ImageRGB& image, std::span<const VisibilitySample> visibility,
                                                       const TraceScene& scene, const Camera& camera,
                                                       const TraceOptions& options, PixelSample sample) {
    const auto t0 = std::chrono::steady_clock::now();
    const WhittedTracer tracer(scene, options);
    ReflectionPassStats out = compositeReflectionsFromVisibility(tracer, image, visibility, camera, sample);
    out.trace.buildSeconds = tracer.caster().buildSeconds();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

ReflectionPassStats compositeReflectionsFromVisibility(const WhittedTracer& tracer, ImageRGB& image,
                                                       std::span<const VisibilitySample> visibility,
                                                       const Camera& camera, PixelSample sample) {
    if (visibility.size() != size_t(image.width) * image.height)
        throw Error("ray pass: visibility buffer of " + std::to_string(visibility.size()) + " samples for a " +
                    std::to_string(image.width) + " x " + std::to_string(image.height) + " image");
    const auto t0 = std::chrono::steady_clock::now();
    const TraceScene& scene = tracer.scene();
    ReflectionPassStats out;
    std::vector<TraceStats> rowStats(image.height);
    std::vector<size_t> rowPixels(image.height, 0), rowSpecular(image.height, 0);
    // The samples of one set (--spp) seed their numbers with the pixel's own index and take their
    // slots of its light samples; a sample on its own (count 1) seeds pixel + index x pixels.
    const uint32_t seedBase = directSeedBase(sample, image.width * image.height);
    const LightShare share{directSlot(sample), directSlots(sample)};
    tbb::parallel_for(uint32_t(0), image.height, [&](uint32_t y) {
        for (uint32_t x = 0; x < image.width; ++x) {
            const VisibilitySample& s = visibility[size_t(y) * image.width + x];
            if (!s.hit() || !tracer.traces(s.triangle)) continue;
            const Ray ray = primaryRay(camera, image.width, image.height, float(x) + sample.offset.x,
                                       float(y) + sample.offset.y);
            image.set(x, y, tracer.traceFromHit(ray, firstHitFromVisibility(scene, ray, s), &rowStats[y], nullptr,
                                                seedBase + y * image.width + x, share));
            ++rowPixels[y];
            if (scene.materials[scene.triangleMaterial[s.triangle]].specular()) ++rowSpecular[y];
        }
    });
    for (uint32_t y = 0; y < image.height; ++y) {
        out.trace += rowStats[y];
        out.tracedPixels += rowPixels[y];
        out.specularPixels += rowSpecular[y];
    }
    out.trace.traceSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.seconds = out.trace.traceSeconds;
    return out;
}

}  // namespace luz
