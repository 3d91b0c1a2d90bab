// The element Jacobi sweep in compute shaders (patches and elements, element_gathering.h):
// per sweep, one workgroup per element row of the patches x elements matrix gathers from the patch
// radiosities (element_jacobi.comp), then one invocation per patch forms the area mean of its
// elements (element_patch_mean.comp). The residual is reduced on the GPU and read back every few
// sweeps, and the stop is the CPU's (error bound, describeBoundedStop). jacobi_gpu.h's twin.
#pragma once

#include "radiosity/elements/element_gathering.h"
#include "radiosity/solve/jacobi_gpu.h"

namespace luz {

namespace vk {
class Context;
}

// start: B_e to start from (empty: E). The result's radiosity is per element. Throws luz::Error
// when float64 is asked for and the device lacks it.
SolveResult solveElementJacobiGpu(vk::Context& context, const ElementMatrix& F, const ElementMesh& elements,
                                  const RadiosityProblem& problem, const SolveOptions& options,
                                  std::vector<glm::dvec3> start = {}, const GpuSolveOptions& gpu = {});

// As an ElementGatherFn (context must outlive it).
ElementGatherFn gpuElementJacobi(vk::Context& context, const GpuSolveOptions& gpu = {});

}  // namespace luz
