// Where each stage runs (see stage_plan.h).
#include "cli/stage_plan.h"

#include "core/strings.h"

namespace luz {

// From docs/gpu_cpu_table.md (`luz bench table`, 2 355 patches, Cornell box, lavapipe on 2 cores,
// 2026-12-24 21:31 UTC): progressive refinement as luz render runs it 6.203 s on the device against
// 0.99 s on the CPU; the ray pass on mirror_glass 0.09841 s against 0.01496 s.
const StageMeasure& lavapipeRadiosityMeasure() {
    static const StageMeasure m{"radiosity (hemicubes and solve)", 6.203 / 0.99,
                                "docs/gpu_cpu_table.md, progressive refinement at 2 355 patches"};
    return m;
}

const StageMeasure& lavapipeRayPassMeasure() {
    static const StageMeasure m{"ray pass", 0.09841 / 0.01496, "docs/gpu_cpu_table.md, mirror_glass"};
    return m;
}

namespace {

bool isGpu(VkPhysicalDeviceType type) {
    return type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU || type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ||
           type == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
}

Device byMeasure(const StageMeasure& m, const vk::DeviceReport& device, std::vector<std::string>& why) {
    const bool cpuFaster = m.deviceOverCpu > 1.0;
    why.push_back(strf("%s on the %s: %s is a CPU implementation of Vulkan, where the device path took %.1fx the "
                       "CPU twin's time (%s)", m.stage, cpuFaster ? "CPU" : "device", device.name.c_str(),
                       m.deviceOverCpu, m.source));
    return cpuFaster ? Device::cpu : Device::gpu;
}

}  // namespace

StagePlan planStages(Device requested, const vk::DeviceReport& device, uint32_t deepestTree, uint32_t gpuDepthLimit) {
    StagePlan plan;
    if (requested != Device::automatic) {
        plan.radiosity = plan.reflections = requested;
        plan.why.push_back(strf("every stage on the %s (--device %s)", requested == Device::gpu ? "device" : "CPU",
                                requested == Device::gpu ? "gpu" : "cpu"));
        return plan;
    }
    if (isGpu(device.type)) {
        plan.why.push_back(strf("every stage on %s (a %s)", device.name.c_str(), vk::deviceTypeName(device.type)));
    } else {
        plan.radiosity = byMeasure(lavapipeRadiosityMeasure(), device, plan.why);
        plan.reflections = byMeasure(lavapipeRayPassMeasure(), device, plan.why);
    }
    if (plan.reflections == Device::gpu && deepestTree > gpuDepthLimit) {
        plan.reflections = Device::cpu;
        plan.why.push_back(strf("ray pass on the CPU: --max-depth %u is deeper than the device tracer's %u", deepestTree,
                                gpuDepthLimit));
    }
    return plan;
}

}  // namespace luz
