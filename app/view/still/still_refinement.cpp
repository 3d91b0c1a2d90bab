// luz view's adaptive samples at rest (see still_refinement.h).
#include "view/still/still_refinement.h"

#include <algorithm>
#include <chrono>
#include <span>
#include <utility>

namespace luz::view {

StillRefinement::StillRefinement(const RefineOptions& options)
    : options_(options), samples_(options.samples ? refinementSamples(options.samples) : std::vector<PixelSample>{}) {}

void StillRefinement::reset() {
    pixels_.clear();
    next_ = 0;
    started_ = false;
    image_ = ImageRGB{};
}

void StillRefinement::begin(ImageRGB mean, const SampleRange& range) {
    pixels_ = pixelsToSampleAgain(range, mean, options_.contrast);
    image_ = std::move(mean);
    next_ = 0;
    started_ = true;
}

bool StillRefinement::advance(const WhittedTracer& tracer, const Camera& camera, double budgetMs) {
    // Each pixel's new samples depend on that pixel alone, so the image does not depend on how
    // the frames cut the list.
    constexpr size_t kChunk = 1024;  // 16 of refinePixelsByRays's parallel tasks, some 20 ms on two cores
    const auto t0 = std::chrono::steady_clock::now();
    while (next_ < pixels_.size()) {
        const size_t count = std::min(kChunk, pixels_.size() - next_);
        refinePixelsByRays(tracer, camera, std::span<const uint32_t>(pixels_).subspan(next_, count), samples_, image_);
        next_ += count;
        if (std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() >= budgetMs) break;
    }
    return done();
}

}  // namespace luz::view
