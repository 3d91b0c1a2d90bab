// Exposure and tone mapping for the PNG beside each EXR: linear radiance times an exposure,
// clamped to [0, 1] and encoded with the sRGB transfer function to 8 bits.
#pragma once

#include <cstdint>
#include <vector>

#include "render/image.h"

namespace luz {

// The default exposure: the brightest non-emitter pixel (its 99.5th percentile of max channel,
// so a few hot pixels do not decide it) maps to 1, so a white wall is not clipped. Emitters
// (emitterMask) clip, as they should. 1 when the image has no lit non-emitter pixel.
float autoExposure(const ImageRGB& image);

// sRGB 8-bit, 3 bytes per pixel.
std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, float exposure);

float srgbEncode(float linear);

}  // namespace luz
