// `luz info`: every Vulkan device, what it supports, and whether luz would use it.
#include <cstdio>

#include "cli/commands.h"
#include "cli/stage_plan.h"
#include "vk/context.h"

namespace luz {

int runInfo(const RenderOptions& options) {
    vk::ContextOptions contextOptions = vk::ContextOptions::fromEnvironment();
    if (!options.vkDevice.empty()) contextOptions.device = options.vkDevice;
    const auto reports = vk::Context::listDevices(contextOptions);
    int best = -1;
    for (size_t i = 0; i < reports.size(); ++i)
        if (reports[i].score > (best < 0 ? -1 : reports[size_t(best)].score)) best = int(i);
    std::printf("luz %s: %zu Vulkan device(s)\n", LUZ_VERSION, reports.size());
    for (const auto& r : reports) {
        std::printf("\n[%u] %s (%s)\n", r.index, r.name.c_str(), vk::deviceTypeName(r.type));
        std::printf("    Vulkan %u.%u.%u, driver %s\n", VK_API_VERSION_MAJOR(r.apiVersion), VK_API_VERSION_MINOR(r.apiVersion),
                    VK_API_VERSION_PATCH(r.apiVersion), r.driver.c_str());
        std::printf("    device-local memory %.1f GiB, max image %u\n", r.deviceLocalBytes / 1073741824.0, r.maxImageDimension2D);
        std::printf("    float64 %s, geometry shader %s, multiview %s, float atomics %s, timestamps %s (%.3g ns)\n",
                    r.float64 ? "yes" : "no", r.geometryShader ? "yes" : "no", r.multiview ? "yes" : "no",
                    r.atomicFloatAdd ? "yes" : "no", r.timestamps ? "yes" : "no", r.timestampPeriodNs);
        if (r.score < 0) {
            for (const auto& why : r.rejectReasons) std::printf("    not usable: %s\n", why.c_str());
        } else if (contextOptions.device.empty()) {
            std::printf("    %s\n", int(r.index) == best ? "luz uses this device (best type: discrete > integrated > virtual > CPU)"
                                                        : "usable; luz prefers another device (override with --vk-device or LUZ_DEVICE)");
            // Where --device auto puts each stage on this device, and why (cli/stage_plan.h).
            for (const std::string& why : planStages(Device::automatic, r, 0, ~0u).why)
                std::printf("    --device auto: %s\n", why.c_str());
        }
    }
    if (!contextOptions.device.empty()) std::printf("\ndevice override: '%s'\n", contextOptions.device.c_str());
    return 0;
}

}  // namespace luz
