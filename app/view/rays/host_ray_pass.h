// luz view's ray pass on the CPU twin (the default on lavapipe, cli/stage_plan.h), with the
// device pass's contract (view/rays/device_ray_pass.h): every specular pixel's ray tree, as luz render
// composites it (render/composite.h), traced once a view, and, with `allPixels` (--direct pixel while the
// camera rests), the diffuse pixels' trees too, a budgeted share per frame: their direct light by
// shadow rays (Shirley 1990; Chen et al. 1991) accumulates over still frames, each pixel shown as
// the Gouraud radiosity until its own tree is traced for this view. A new view or solution starts
// again (viewChanged). The tracer persists across frames (one accelerator for the whole run).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/image.h"
#include "render/raster/subpixel.h"
#include "render/raster/visibility.h"

namespace luz::view {

class HostRayPass {
public:
    // The wall time a frame's diffuse trees aim at: the device pass's budget (10 fps with the raster).
    static constexpr double kBudgetMilliseconds = 40.0;
    // Diffuse pixels are traced in the order of a 16 x 16 ordered-dither (Bayer) pattern: every
    // block gets its first pixel before any gets its second, so a still view fills in evenly.
    static constexpr uint32_t kOrderBlock = 16;

    // image: the Gouraud image, composited in place; visibility: its visibility buffer (one sample
    // per pixel). viewChanged: a new camera, solution or direct mode since the last call (every
    // cached tree is stale). complete: every pending tree now, whatever the budget (a screenshot).
    // sample: the subpixel sample the visibility was drawn at (its primary rays and random numbers,
    // as luz render's composite takes them; a new sample is a new view).
    ReflectionPassStats run(const WhittedTracer& tracer, ImageRGB& image, std::span<const VisibilitySample> visibility,
                            const Camera& camera, bool viewChanged, bool allPixels, bool complete = false,
                            PixelSample sample = {});

    // The diffuse trees' wall-time budget per call (default kBudgetMilliseconds): with 0, each
    // call traces one batch of kBatch pixels (tests count on it).
    void setBudgetMilliseconds(double ms) { budgetMs_ = ms; }
    static constexpr size_t kBatch = 1024;  // diffuse trees traced between two looks at the clock

    // The same pass for a scene target on the device (view/rays/device_ray_pass's recordHostTrees): no
    // host image; `pixels` and `radiance` (a = 1) get what the target must be given now: every
    // pixel the pass shows for this view, or with targetCurrent (the target holds this view's
    // Gouraud image and the trees given before) only those traced in this call.
    ReflectionPassStats runList(const WhittedTracer& tracer, std::span<const VisibilitySample> visibility, uint32_t width,
                                uint32_t height, const Camera& camera, bool viewChanged, bool allPixels, bool targetCurrent,
                                std::vector<uint32_t>& pixels, std::vector<glm::vec4>& radiance, PixelSample sample = {});

    // Of the pixels the last call shows traced (the specular ones; every visible one with
    // allPixels), the share traced for this view (0..1; 1 when it shows none).
    double progress() const { return shownPixels_ ? double(tracedShown_) / double(shownPixels_) : 1.0; }

private:
    void resize(uint32_t width, uint32_t height);
    // Traces what this call owes the view into cache_ (see run); kind_ says which pixels it shows.
    ReflectionPassStats trace(const WhittedTracer& tracer, std::span<const VisibilitySample> visibility, uint32_t width,
                              uint32_t height, const Camera& camera, bool viewChanged, bool allPixels, bool complete,
                              PixelSample sample);
    enum class Kind : uint8_t { none, specular, diffuse };

    uint32_t width_ = 0, height_ = 0;
    std::vector<uint32_t> order_;      // every pixel index, in the dither order
    std::vector<glm::vec3> cache_;     // the pixels' traced radiance
    std::vector<uint32_t> stamp_;      // the epoch each was traced in (0: never)
    std::vector<uint32_t> tracedIn_;   // the call each was last traced in
    std::vector<Kind> kind_;           // the last call's: which pixels the pass shows
    uint32_t call_ = 0;
    uint32_t epoch_ = 1;
    double budgetMs_ = kBudgetMilliseconds;
    size_t cursor_ = 0;                // order_ entries visited in this epoch
    size_t shownPixels_ = 0, tracedShown_ = 0;
};

// Rank of cell (x, y) of a 2^bits x 2^bits ordered-dither matrix (Bayer 1973): 0 .. 4^bits - 1,
// each rank once, consecutive ranks far apart.
uint32_t bayerRank(uint32_t x, uint32_t y, uint32_t bits);

}  // namespace luz::view
