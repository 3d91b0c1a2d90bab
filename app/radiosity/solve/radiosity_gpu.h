// The radiosity stage on the Vulkan device (`--device gpu`): hemicube form factors rasterized on
// the GPU, then Jacobi or progressive refinement in compute shaders. Gauss-Seidel and Gaussian
// elimination have no GPU form here: they take the GPU's matrix and solve on the CPU, and the
// stats say so.
#pragma once

#include "radiosity/solve/radiosity_cpu.h"

namespace luz {

namespace vk {
class Context;
}

struct GpuRadiositySolution {
    RadiositySolution solution;
    const char* formFactorDevice = "gpu";
    const char* solveDevice = "gpu";
};

// Throws luz::Error for a scene with a specular material unless settings.specular.maxDepth is 0:
// extended form factors (specular_paths.h) are CPU-only, and the device must not give the old rows.
GpuRadiositySolution solveRadiosityGpu(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                       const RadiositySettings& settings, bool float64);

}  // namespace luz
