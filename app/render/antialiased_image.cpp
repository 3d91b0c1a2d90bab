// The view-dependent passes per subpixel sample, averaged (box filter).
#include "render/antialiased_image.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "raytrace/whitted_gpu.h"
#include "render/composite_gpu.h"
#include "render/raster/subpixel.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

uint32_t lightSamplesPerSubpixelSample(uint32_t perPixel, uint32_t samplesPerPixel) {
    return std::max(1u, (perPixel + samplesPerPixel - 1) / std::max(samplesPerPixel, 1u));
}

ImageRGB SampleSum::mean(uint32_t count) const {
    ImageRGB image(width, height);
    const float weight = 1.0f / float(count);  // the box filter: every sample alike
    for (size_t i = 0; i < rgb.size(); ++i) image.rgb[i] = rgb[i] * weight;
    image.emitterMask = emitter;
    return image;
}

void addSubpixelSamples(vk::Context& context, GouraudRaster& raster, const Camera& camera, float sceneDiagonal,
                        std::span<const PixelSample> samples, const WhittedTracer* cpuTracer,
                        GpuWhittedTracer* gpuTracer, SampleSum& sum, AntialiasedImage& out,
                        std::span<const uint8_t> only) {
    const size_t pixels = size_t(raster.width()) * raster.height();
    if (sum.width != raster.width() || sum.height != raster.height()) sum.reset(raster.width(), raster.height());
    bool timed = out.gpuRasterSeconds >= 0.0 || out.rasterSeconds == 0.0;
    double gpuMs = std::max(out.gpuRasterSeconds, 0.0) * 1e3;
    for (const PixelSample& sample : samples) {
        const auto sampleStart = Clock::now();
        double ms = 0.0;
        ImageRGB image = raster.draw(camera, sceneDiagonal, &ms, sample.offset);
        out.rasterSeconds += since(sampleStart);
        if (context.report().timestamps) gpuMs += ms;
        else timed = false;
        if (gpuTracer || cpuTracer) {
            const ReflectionPassStats pass =
                gpuTracer ? compositeReflectionsGpu(*gpuTracer, image, raster, camera, sample, only)
                          : compositeReflectionsFromVisibility(*cpuTracer, image, raster.visibility(), camera, sample);
            out.rays.specularPixels += pass.specularPixels;
            out.rays.tracedPixels += pass.tracedPixels;
            out.rays.trace += pass.trace;
            out.rays.seconds += pass.seconds;
        }
        for (size_t i = 0; i < 3 * pixels; ++i) sum.rgb[i] += image.rgb[i];
        for (size_t i = 0; i < pixels; ++i) sum.emitter[i] |= image.emitterMask[i];
        if (sum.keepRange) sum.range.add(image);
        if (sample.index > 0) out.extraSeconds += since(sampleStart);
    }
    out.gpuRasterSeconds = timed ? gpuMs / 1e3 : -1.0;
}

AntialiasedImage renderAntialiased(vk::Context& context, GouraudRaster& raster, const Camera& camera,
                                   float sceneDiagonal, const AntialiasOptions& options) {
    AntialiasedImage out;
    const std::vector<PixelSample> samples = subpixelSamples(options.samplesPerPixel);
    // One accelerator (and its upload) for every sample.
    const auto buildStart = Clock::now();
    std::unique_ptr<WhittedTracer> cpuTracer;
    std::unique_ptr<GpuWhittedTracer> gpuTracer;
    if (options.trace && options.rayPassOnDevice)
        gpuTracer = std::make_unique<GpuWhittedTracer>(context, *options.trace, options.traceOptions);
    else if (options.trace)
        cpuTracer = std::make_unique<WhittedTracer>(*options.trace, options.traceOptions);
    const double buildSeconds = since(buildStart);
    const bool refine = options.refine.samples > 0 && samples.size() >= 2 && options.trace &&
                        options.traceOptions.directPixel;
    SampleSum sum;
    sum.keepRange = refine;
    addSubpixelSamples(context, raster, camera, sceneDiagonal, samples, cpuTracer.get(), gpuTracer.get(), sum, out);
    out.image = sum.mean(uint32_t(samples.size()));
    if (refine) {
        const auto refineStart = Clock::now();
        const std::vector<uint32_t> pixels = pixelsToSampleAgain(sum.range, out.image, options.refine.contrast);
        sum.range = SampleRange{};  // its memory back before the new samples
        const std::vector<PixelSample> more = refinementSamples(options.refine.samples);
        if (cpuTracer) {
            out.refined = refinePixelsByRays(*cpuTracer, camera, pixels, more, out.image);
            out.rays.trace += out.refined.trace;
            out.rays.seconds += out.refined.seconds;
        } else if (!pixels.empty()) {
            SampleSum again;
            std::vector<uint8_t> only(size_t(raster.width()) * raster.height(), 0);
            for (uint32_t p : pixels) only[p] = 1;
            const double extra = out.extraSeconds;  // --spp's own, without the refinement's
            addSubpixelSamples(context, raster, camera, sceneDiagonal, more, nullptr, gpuTracer.get(), again, out, only);
            out.extraSeconds = extra;
            takeRefinedPixels(again.mean(uint32_t(more.size())), pixels, out.image);
            out.refined.pixels = pixels.size();
        }
        out.refined.seconds = since(refineStart);
    }
    if (gpuTracer || cpuTracer) {
        out.rays.seconds += buildSeconds;
        out.rays.trace.buildSeconds = gpuTracer ? gpuTracer->buildSeconds() : cpuTracer->caster().buildSeconds();
    }
    return out;
}

}  // namespace luz
