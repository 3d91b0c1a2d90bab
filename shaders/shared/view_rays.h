// Layouts of luz view's device-resident reflection pass (app/view/device_ray_pass), shared by C++
// and GLSL: the specular pixels are listed on the device from the frame's own visibility buffer,
// traced by shaders/whitted.comp from that list, and written back into the scene target, all in
// the frame's command buffer (no readback, no host composite, no upload).
#ifndef LUZ_SHARED_VIEW_RAYS_H
#define LUZ_SHARED_VIEW_RAYS_H

#include "shared/lang.h"
#include "shared/whitted_gpu.h"

LUZ_NAMESPACE_BEGIN

// Groups of the tracer's size; the list is padded to whole groups, so the tracer's indirect
// dispatch covers it exactly. The per-pixel steps (select, resolve) take kViewRayPixelsPerLane
// pixels per invocation: lavapipe pays a fixed cost per workgroup, 14 400 of them at 1280 x 720.
const uint kViewRayGroupSize = kWhittedGroupSize;
const uint kViewRayPixelsPerLane = 1u;

// view_rays.comp's storage buffers (set 0).
const uint kViewRayBindingVisibility = 0u;  // uvec4 per pixel: the scene pass's visibility buffer
const uint kViewRayBindingSpecular = 1u;    // uint per triangle: 1 where its material is specular
const uint kViewRayBindingList = 2u;        // uint per listed pixel: y * width + x (kWhittedNoPixel: padding)
const uint kViewRayBindingCount = 3u;       // ViewRayCount
const uint kViewRayBindingCache = 4u;       // vec4 per pixel: a ray tree's radiance (rgb), the epoch it was traced in (a)
const uint kViewRayBindingTraced = 5u;      // vec4 per listed pixel: the tracer's output
const uint kViewRayBindingShown = 6u;       // uint per traced-kind pixel of the frame (the composite's list)
const uint kViewRayBindings = 7u;

// view_ray_composite.comp's bindings (set 0): the scene target, then view_rays.comp's buffers
// at their bindings + 1.
const uint kViewCompositeBindingImage = 0u;  // rgba32f storage image, GENERAL

// Interleaved tracing (the frame's ray budget): a frame traces the specular pixels (with
// allPixels, every visible pixel: --direct pixel's diffuse trees, while the camera rests) of one cell
// of every stride x stride block (phase = that cell), those whose cached tree is not from the
// current epoch (a new camera or solution starts one). A still view so completes in stride^2
// frames and then traces nothing; while it moves, each pixel shows its own tree if traced in this
// epoch, else its block's traced cell's (an image at 1/stride resolution), else its last one; a
// diffuse pixel shows its own tree of this epoch or else the Gouraud radiosity beneath it.
struct ViewRayCount {
    uint groupsX, groupsY, groupsZ;  // the tracer's VkDispatchIndirectCommand
    uint listed;                     // pixels listed this frame
    uint specular;                   // pixels of the kind traced (specular; all with allPixels), listed in Shown
    uint compositeX, compositeY, compositeZ;  // the composite's VkDispatchIndirectCommand (offset 20)
};
const uint kViewRayCompositeArgsOffset = 20u;

const uint kViewRaySelect = 0u;   // list this phase's specular pixels not traced in this epoch
const uint kViewRayFinish = 1u;   // one group: the indirect dispatch, the list padded
const uint kViewRayScatter = 2u;  // per listed pixel: the traced tree into the cache, stamped
struct ViewRayPush {
    uint mode;
    uint pixelCount;     // width * height
    uint triangleCount;  // entries of the specular flags
    uint width;
    uint height;
    uint stride;         // block side (1: every pixel every frame)
    uint phase;          // the block cell traced this frame: py * stride + px
    uint epoch;          // 1, 2, ...: stamps below it are stale (below 2^24: exact as a float)
    uint allPixels;      // 1: every visible pixel is traced (--direct pixel, the camera at rest)
    uint onlyListed;     // only this frame's phase is selected (not Shown) and composited (the target holds the rest)
    uint cellsX;         // onlyListed: the phase's cells per row (its pixels x = cx * stride + phase % stride)
    uint cellCount;      // onlyListed: the phase's cells in all
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::ViewRayCount) == 32);
static_assert(sizeof(luz::shared::ViewRayPush) == 48);
#endif

#endif
