// Whether a width x height image can be made on this device, checked before any work: the raster
// pass's targets (colour, depth and visibility images, their readback and storage buffers; about
// 84 bytes a pixel, all at once) are allocated once as a probe. A size that does not fit is a
// UsageError naming the device, the reason and the largest size of the same aspect that fits, not
// VK_ERROR_OUT_OF_DEVICE_MEMORY after the whole solve. Also the host memory the image will take
// (the host copies, and on a CPU Vulkan driver such as lavapipe the device memory too) is stated
// when it is large and refused when it is above what the machine has free.
#pragma once

#include <cstdint>

namespace luz::vk {
class Context;
}

namespace luz {

// Host bytes a width x height image adds to a render at its peak (measured: see image_fit.cpp);
// deviceIsHost: a CPU Vulkan driver, whose device memory is host memory.
uint64_t imageHostBytes(uint32_t width, uint32_t height, bool deviceIsHost, uint32_t rasterSets = 1);

// Throws UsageError when the image does not fit the device or the host's free memory, naming the
// largest size of the same aspect that fits; states the host memory when it is above 1 GiB.
// rasterSets: how many sets of raster targets the command holds at once (luz view: its scene pass
// and the reflection pass's raster, 2), probed together.
void checkImageFits(vk::Context& context, uint32_t width, uint32_t height, uint32_t rasterSets = 1);

// The host-memory half alone, for a command with no raster pass (luz reference's CPU path tracer):
// `bytesPerPixel` host bytes a pixel at the command's peak.
void checkHostImageFits(uint32_t width, uint32_t height, uint64_t bytesPerPixel);

}  // namespace luz
