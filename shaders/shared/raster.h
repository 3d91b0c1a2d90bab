// Layouts of the Gouraud raster pass, shared by C++ and GLSL.
#ifndef LUZ_SHARED_RASTER_H
#define LUZ_SHARED_RASTER_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// Vertex attribute locations.
const uint kRasterPositionLocation = 0u;  // vec3, world space, metres
const uint kRasterRadianceLocation = 1u;  // vec3, radiance B / pi (emitters: L_e + reflected); textured: H / pi
const uint kRasterEmitterLocation = 2u;   // float, 1 on emitters (for exposure), else 0
const uint kRasterBaseUvLocation = 3u;     // vec2, base colour texture coordinates
const uint kRasterEmissiveUvLocation = 4u; // vec2, emissive texture coordinates
const uint kRasterMaterialLocation = 5u;   // uint, RasterMaterial index; kNoTexture: untextured

// The visibility buffer (second colour attachment, RGBA32_UINT): per pixel the triangle index in
// PatchMesh::triangleIndices() order (= TraceScene order; kVisibilityNone where no triangle is
// seen), then the barycentrics u, v of corners 1 and 2 as float bits, then 0.
const uint kVisibilityNone = 0xffffffffu;

struct RasterPushConstants {
    mat4 clipFromWorld;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::RasterPushConstants) == 64);
#endif

#endif
