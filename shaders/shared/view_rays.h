// Layouts of luz view's device-resident reflection pass (app/view/device_ray_pass), shared by C++
// and GLSL: the specular pixels are listed on the device from the frame's own visibility buffer,
// traced by shaders/whitted.comp from that list, and written back into the scene target, all in
// the frame's command buffer (no readback, no host composite, no upload).
#ifndef LUZ_SHARED_VIEW_RAYS_H
#define LUZ_SHARED_VIEW_RAYS_H

#include "shared/lang.h"
#include "shared/whitted_gpu.h"

LUZ_NAMESPACE_BEGIN

// One invocation per pixel (select) or per listed pixel (composite); the list is padded to
// whole groups of the tracer's size, so the tracer's indirect dispatch covers it exactly.
const uint kViewRayGroupSize = kWhittedGroupSize;

// view_rays.comp's storage buffers (set 0).
const uint kViewRayBindingVisibility = 0u;  // uvec4 per pixel: the scene pass's visibility buffer
const uint kViewRayBindingSpecular = 1u;    // uint per triangle: 1 where its material is specular
const uint kViewRayBindingList = 2u;        // uint per listed pixel: y * width + x (kWhittedNoPixel: padding)
const uint kViewRayBindingCount = 3u;       // ViewRayCount
const uint kViewRayBindings = 4u;           // how many view_rays.comp has

// view_ray_composite.comp's bindings (set 0).
const uint kViewCompositeBindingImage = 0u;   // the scene target (rgba32f storage image, GENERAL)
const uint kViewCompositeBindingList = 1u;    // as kViewRayBindingList
const uint kViewCompositeBindingTraced = 2u;  // vec4 per listed pixel: the tracer's output
const uint kViewCompositeBindingCount = 3u;   // ViewRayCount

// The list's length and the tracer's indirect dispatch, in one buffer (the first three words are
// a VkDispatchIndirectCommand). Zeroed before every frame's select pass.
struct ViewRayCount {
    uint groupsX, groupsY, groupsZ;
    uint listed;  // specular pixels listed this frame
};

const uint kViewRaySelect = 0u;  // mode: list the specular pixels
const uint kViewRayFinish = 1u;  // mode: one group writes the dispatch and pads the list
struct ViewRayPush {
    uint mode;
    uint pixelCount;     // width * height
    uint triangleCount;  // entries of the specular flags
    uint width;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::ViewRayCount) == 16);
static_assert(sizeof(luz::shared::ViewRayPush) == 16);
#endif

#endif
