// The raw rate of the device's rasterizer, the practical limit of the hemicube pass: a minimal
// z-buffered draw of a given number of triangles covering a given number of pixels into an
// R32_UINT target, timed with GPU timestamps.
#pragma once

#include <cstdint>

namespace luz {

namespace vk {
class Context;
}

struct RasterRate {
    double trianglesPerSecond = 0.0;
    double pixelsPerSecond = 0.0;  // covered fragments per second
    double seconds = 0.0;
};

// Draws `triangles` screen-aligned triangles, each covering about pixelsPerTriangle pixels, in
// drawsCount draws, on a width x height target.
RasterRate measureRasterRate(vk::Context& context, uint32_t width, uint32_t height, uint32_t triangles,
                             double pixelsPerTriangle, uint32_t drawCount);

}  // namespace luz
