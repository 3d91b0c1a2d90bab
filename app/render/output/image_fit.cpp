// The image-size check before work (see image_fit.h).
#include "render/output/image_fit.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/host_memory.h"
#include "core/log.h"
#include "core/strings.h"
#include "render/raster/gouraud_raster.h"
#include "vk/context.h"

namespace luz {
namespace {

// The raster targets a GouraudRaster allocates: RGBA32F colour (16), D32 depth (4), visibility
// image (16), readback and visibility readback buffers (16 + 16), visibility storage (16).
constexpr uint64_t kDeviceBytesPerPixel = 84;
// Host copies: the linear image (12), the visibility samples read back (16), the tone-mapped
// 8-bit PNG (4) and the EXR's rows (4). Measured on lavapipe (peak RSS of luz render --device cpu,
// mirror_glass and the Cornell box, 1024^2 against 2048^2): 119 bytes a pixel in all, with or
// without the CPU ray pass, i.e. 84 device + 35 host. Since --refine-spp (on by default) also each
// pixel's least and greatest sample (24, render/adaptive_samples.h): measured 163 in all.
constexpr uint64_t kHostBytesPerPixel = 60;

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

// The largest scale of the image's aspect whose `host` bytes fit in `available` (1: all fits). The
// size named is kept 10 % under the limit: the per-pixel figures are measured peaks, and under an
// address-space limit the allocator's and the threads' reservations count too.
double hostScale(uint64_t host, uint64_t available) {
    return available > 0 && host > available ? std::sqrt(0.9 * double(available) / double(host)) : 1.0;
}

std::string hostReason(uint64_t host, uint64_t available, const char* note) {
    return strf("it needs about %s of host memory%s and %s is free", gib(host).c_str(), note, gib(available).c_str());
}

[[noreturn]] void refuse(uint32_t width, uint32_t height, const std::string& reasons, double scale) {
    throw UsageError(strf("--width %u --height %u: %s; the largest image of this aspect that fits is %u x %u", width,
                          height, reasons.c_str(), uint32_t(width * scale), uint32_t(height * scale)));
}

void stateHost(uint32_t width, uint32_t height, uint64_t host, const char* note) {
    if (host > (uint64_t(1) << 30))
        log::info(strf("a %u x %u image takes about %s of host memory%s", width, height, gib(host).c_str(), note));
}

constexpr const char* kDeviceIsHostNote = " (the CPU Vulkan driver's device memory is host memory)";

}  // namespace

uint64_t imageHostBytes(uint32_t width, uint32_t height, bool deviceIsHost, uint32_t rasterSets) {
    return uint64_t(width) * height * (kHostBytesPerPixel + (deviceIsHost ? kDeviceBytesPerPixel * rasterSets : 0));
}

void checkImageFits(vk::Context& context, uint32_t width, uint32_t height, uint32_t rasterSets) {
    const std::string device = context.report().name;
    const bool deviceIsHost = context.report().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    const uint64_t host = imageHostBytes(width, height, deviceIsHost, rasterSets), available = availableHostBytes();
    // The largest scale of this aspect that fits the host's free memory, and the device.
    const double hostFit = hostScale(host, available);
    const char* note = deviceIsHost ? kDeviceIsHostNote : "";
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
    const double scale = std::min(hostFit, deviceScale);
    if (scale < 1.0) {
        std::string reasons;
        if (deviceScale < 1.0)
            reasons = strf("%s cannot hold its raster targets (%s: %s)", device.c_str(),
                           gib(uint64_t(width) * height * kDeviceBytesPerPixel * rasterSets).c_str(), why.c_str());
        if (hostFit < 1.0) reasons += (reasons.empty() ? "" : "; ") + hostReason(host, available, note);
        refuse(width, height, reasons, scale);
    }
    stateHost(width, height, host, note);
}

void checkHostImageFits(uint32_t width, uint32_t height, uint64_t bytesPerPixel) {
    const uint64_t host = uint64_t(width) * height * bytesPerPixel, available = availableHostBytes();
    const double scale = hostScale(host, available);
    if (scale < 1.0) refuse(width, height, hostReason(host, available, ""), scale);
    stateHost(width, height, host, "");
}

}  // namespace luz
