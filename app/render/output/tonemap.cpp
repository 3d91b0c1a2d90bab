// Exposure and sRGB tone mapping.
#include "render/output/tonemap.h"

#include <algorithm>
#include <cmath>

namespace luz {

float srgbEncode(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float autoExposure(const ImageRGB& image) {
    std::vector<float> levels;
    levels.reserve(size_t(image.width) * image.height);
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
        if (!image.emitterMask.empty() && image.emitterMask[i]) continue;
        const float m = std::max({image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]});
        if (std::isfinite(m) && m > 0.0f) levels.push_back(m);
    }
    if (levels.empty()) return 1.0f;
    const size_t k = std::min(levels.size() - 1, size_t(0.995 * double(levels.size())));
    std::nth_element(levels.begin(), levels.begin() + long(k), levels.end());
    return levels[k] > 0.0f ? 1.0f / levels[k] : 1.0f;
}

std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, float exposure) {
    std::vector<uint8_t> out(image.rgb.size());
    for (size_t i = 0; i < image.rgb.size(); ++i) {
        const float v = std::isfinite(image.rgb[i]) ? image.rgb[i] * exposure : 0.0f;
        out[i] = uint8_t(std::lround(srgbEncode(v) * 255.0f));
    }
    return out;
}

}  // namespace luz
