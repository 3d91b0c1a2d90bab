// luz view's adaptive samples at rest (--refine-spp N, render/adaptive_samples.h): once the still
// view's --spp samples are all summed (view/still/subpixel_sum.h, which keeps each pixel's least and
// greatest sample beside the sum), the pixels whose samples disagree are picked by luz render's
// rule and sampled again at its N new points, a budgeted share of them a frame, until the window
// shows luz render's image. The new samples are the CPU twin's primary rays
// (refinePixelsByRays) whichever device traces the frames: the device's way, N raster passes of
// the whole view, would stall a frame on lavapipe, and the twins' refined images agree on the
// mean (1.5e-4 of it on the Cornell box, docs/antialiasing.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "raytrace/whitted_cpu.h"
#include "render/adaptive_samples.h"
#include "render/image.h"
#include "render/refine_options.h"

namespace luz::view {

class StillRefinement {
public:
    explicit StillRefinement(const RefineOptions& options);

    // Whether a still view of `spp` samples a pixel is refined at all (N > 0, two samples or more).
    bool applies(uint32_t spp) const { return options_.samples > 0 && spp >= 2; }
    void reset();  // the still view changed: nothing picked
    bool started() const { return started_; }
    bool done() const { return started_ && next_ >= pixels_.size(); }

    // Picks the pixels from the samples' mean and range as luz render does and starts on them.
    void begin(ImageRGB mean, const SampleRange& range);
    // Samples picked pixels again, 1 024 at a time, until budgetMs of wall time has passed (infinity:
    // all of them); true once every picked pixel is done.
    bool advance(const WhittedTracer& tracer, const Camera& camera, double budgetMs);

    // The mean with the refined pixels so far: luz render's image once done().
    const ImageRGB& image() const { return image_; }
    size_t pixels() const { return pixels_.size(); }
    double progress() const { return pixels_.empty() ? (started_ ? 1.0 : 0.0) : double(next_) / double(pixels_.size()); }

private:
    RefineOptions options_;
    std::vector<PixelSample> samples_;
    std::vector<uint32_t> pixels_;
    size_t next_ = 0;
    bool started_ = false;
    ImageRGB image_;
};

}  // namespace luz::view
