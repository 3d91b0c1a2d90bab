// Layouts of `luz view`'s passes, shared by C++ and GLSL.
#ifndef LUZ_SHARED_VIEW_H
#define LUZ_SHARED_VIEW_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// The patch wireframe: drawn with gouraud.vert (RasterPushConstants at offset 0), its colour
// pushed to the fragment stage after the matrix.
const uint kWirePushOffset = 64u;
struct WirePushConstants {
    vec4 color;  // linear radiance written into the scene target
};

// The present pass: the scene target's linear radiance times exposure, clamped to [0, 1], sRGB
// encoded (by the swapchain's sRGB format, or here when encodeSrgb is 1), as render/output/tonemap.h.
const uint kPresentImageBinding = 0u;
struct PresentPushConstants {
    float exposure;
    uint encodeSrgb;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::WirePushConstants) == 16);
static_assert(sizeof(luz::shared::PresentPushConstants) == 8);
#endif

#endif
