// Where each stage of `luz render` and `luz view` runs (CONVENTIONS.md, --device).
//
// --device gpu and --device cpu force one side. --device auto (the default) runs every stage on
// the Vulkan device when it is a GPU (discrete, integrated or virtual). On a CPU implementation
// of Vulkan (lavapipe) the device path runs on the same cores as the CPU twin, so each stage goes
// where luz measured it faster on such a device (`luz bench table`, docs/gpu_cpu_table.md): the
// measurements are the table below, kept in step with that document. The Gouraud raster always
// runs on the Vulkan device (it is the image).
#pragma once

#include <string>
#include <vector>

#include "cli/options.h"
#include "vk/context.h"

namespace luz {

// One stage's measured cost on a CPU Vulkan implementation: device time / CPU-twin time (above 1:
// the CPU twin is faster), and where the number comes from.
struct StageMeasure {
    const char* stage;
    double deviceOverCpu;
    const char* source;
};
// The radiosity stages (hemicubes and the solve, planned together: the device solvers read the
// device's rows) and the ray pass, as measured on lavapipe.
const StageMeasure& lavapipeRadiosityMeasure();
const StageMeasure& lavapipeRayPassMeasure();

struct StagePlan {
    Device radiosity = Device::gpu;    // hemicube form factors and the solve
    Device reflections = Device::gpu;  // the Whitted ray pass
    std::vector<std::string> why;      // one line per stage, for the log and `luz info`
};

// requested: --device. deepestTree: --max-depth, which the device ray pass may not support
// (gpuDepthLimit): auto then traces on the CPU; an explicit gpu is the caller's usage error.
StagePlan planStages(Device requested, const vk::DeviceReport& device, uint32_t deepestTree, uint32_t gpuDepthLimit);

}  // namespace luz
