// The image-size check before work (see image_fit.h).
#include "render/image_fit.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "render/gouraud_raster.h"
#include "vk/context.h"

namespace luz {
namespace {

// The raster targets a GouraudRaster allocates: RGBA32F colour (16), D32 depth (4), visibility
// image (16), readback and visibility readback buffers (16 + 16), visibility storage (16).
constexpr uint64_t kDeviceBytesPerPixel = 84;
// Host copies: the linear image (12), the visibility samples read back (16), the tone-mapped
// 8-bit PNG (4) and the EXR's rows (4). Measured on lavapipe (peak RSS of luz render --device cpu,
// mirror_glass and the Cornell box, 1024^2 against 2048^2): 119 bytes a pixel in all, with or
// without the CPU ray pass, i.e. 84 device + 35 host.
constexpr uint64_t kHostBytesPerPixel = 36;

// MemAvailable of /proc/meminfo (bytes), 0 when unknown.
uint64_t availableHostBytes() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    uint64_t kib = 0;
    std::string unit;
    while (in >> key >> kib >> unit)
        if (key == "MemAvailable:") return kib * 1024;
    return 0;
}

bool rasterFits(vk::Context& context, uint32_t width, uint32_t height, uint32_t sets, std::string* why) {
    try {
        std::vector<std::unique_ptr<GouraudRaster>> probes;  // all held at once, as the command holds them
        for (uint32_t k = 0; k < sets; ++k) probes.push_back(std::make_unique<GouraudRaster>(context, width, height));
        return true;
    } catch (const Error& e) {
        if (why) *why = e.what();
        return false;
    }
}

std::string gib(uint64_t bytes) { return strf("%.1f GiB", double(bytes) / double(uint64_t(1) << 30)); }

}  // namespace

uint64_t imageHostBytes(uint32_t width, uint32_t height, bool deviceIsHost, uint32_t rasterSets) {
    return uint64_t(width) * height * (kHostBytesPerPixel + (deviceIsHost ? kDeviceBytesPerPixel * rasterSets : 0));
}

void checkImageFits(vk::Context& context, uint32_t width, uint32_t height, uint32_t rasterSets) {
    const std::string device = context.report().name;
    const bool deviceIsHost = context.report().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    const uint64_t host = imageHostBytes(width, height, deviceIsHost, rasterSets), available = availableHostBytes();
    // The largest scale of this aspect that fits the host's free memory, and the device.
    const double hostScale = available > 0 && host > available ? std::sqrt(double(available) / double(host)) : 1.0;
    std::string why;
    double deviceScale = 1.0;
    if (!rasterFits(context, width, height, rasterSets, &why)) {
        // Bisect the scale (a probe is one allocation of each target, cheap).
        double lo = 0.0, hi = 1.0;
        for (int k = 0; k < 14; ++k) {
            const double mid = 0.5 * (lo + hi);
            const uint32_t w = std::max(1u, uint32_t(width * mid)), h = std::max(1u, uint32_t(height * mid));
            (rasterFits(context, w, h, rasterSets, nullptr) ? lo : hi) = mid;
        }
        deviceScale = lo;
    }
    const double scale = std::min(hostScale, deviceScale);
    if (scale < 1.0) {
        std::string reasons;
        if (deviceScale < 1.0)
            reasons = strf("%s cannot hold its raster targets (%s: %s)", device.c_str(),
                           gib(uint64_t(width) * height * kDeviceBytesPerPixel * rasterSets).c_str(), why.c_str());
        if (hostScale < 1.0)
            reasons += strf("%sit needs about %s of host memory%s and %s is free", reasons.empty() ? "" : "; ",
                            gib(host).c_str(), deviceIsHost ? " (the CPU Vulkan driver's device memory is host memory)" : "",
                            gib(available).c_str());
        throw UsageError(strf("--width %u --height %u: %s; the largest image of this aspect that fits is %u x %u", width,
                              height, reasons.c_str(), uint32_t(width * scale), uint32_t(height * scale)));
    }
    if (host > (uint64_t(1) << 30))
        log::info(strf("a %u x %u image takes about %s of host memory%s", width, height, gib(host).c_str(),
                       deviceIsHost ? " (the CPU Vulkan driver's device memory is host memory)" : ""));
}

}  // namespace luz
