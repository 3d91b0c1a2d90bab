// The visibility buffer (an item buffer, Weghorst, Hooper & Greenberg 1984, "Improved
// Computational Methods for Ray Tracing"): per pixel, the triangle the Gouraud pass shows and the
// barycentrics there, so the ray pass starts at its first hit instead of casting eye rays.
#pragma once

#include <cstdint>

#include "raytrace/accel/ray.h"

namespace luz {

// One pixel, as the raster pass writes it (shaders/shared/raster.h): the first triangle seen
// through the pixel centre, in PatchMesh::triangleIndices() (= TraceScene) order, and the
// barycentrics of its corners 1 and 2 there.
struct VisibilitySample {
    uint32_t triangle = kNoTriangle;  // kVisibilityNone (= kNoTriangle) where none
    float u = 0.0f, v = 0.0f;
    uint32_t unused = 0;

    bool hit() const { return triangle != kNoTriangle; }
};
static_assert(sizeof(VisibilitySample) == 16, "VisibilitySample is the RGBA32_UINT texel of the raster pass");

}  // namespace luz
