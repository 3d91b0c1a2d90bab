// A linear-radiance image in host memory: RGB float32 per pixel, row 0 at the top, plus a mask of
// the pixels that see an emitter (so exposure can ignore them).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

struct ImageRGB {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<float> rgb;           // 3 * width * height, W / (m^2 sr) or scene units
    std::vector<uint8_t> emitterMask;  // 1 where the pixel sees an emitter (may be empty)

    ImageRGB() = default;
    ImageRGB(uint32_t w, uint32_t h) : width(w), height(h), rgb(size_t(3) * w * h, 0.0f) {}
    glm::vec3 at(uint32_t x, uint32_t y) const {
        const size_t i = 3 * (size_t(y) * width + x);
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
    void set(uint32_t x, uint32_t y, const glm::vec3& v) {
        const size_t i = 3 * (size_t(y) * width + x);
        rgb[i] = v.x, rgb[i + 1] = v.y, rgb[i + 2] = v.z;
    }
};

}  // namespace luz
