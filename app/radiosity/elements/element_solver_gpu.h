// Patches and elements with adaptive subdivision, the shooting on the Vulkan device: solveElements
// (element_solver.h) with its shots made by ElementShooterGpu (element_shooter_gpu.h, many per
// submission) and, when the device's shooting has converged, the CPU's subdivision pass
// (element_split.h's splitAndShare: the split, and the sharing out of what the parents received,
// its re-gathering rows from batched GPU hemicubes); the new elements are uploaded and the device
// goes on shooting. The same rules as the CPU's, so the same solution to float rounding.
#pragma once

#include "radiosity/elements/element_options.h"
#include "radiosity/elements/element_rows.h"
#include "radiosity/elements/element_shooter_gpu.h"
#include "radiosity/elements/element_solver.h"

namespace luz {

namespace vk {
class Context;
}

struct ElementGpuTimes {
    double shootSeconds = 0.0;    // wall time of the device's shooting (hemicubes and shots)
    double regatherSeconds = 0.0; // wall time of the re-gathering rows
    uint32_t submissions = 0;     // of the shooting
    double gpuSeconds = 0.0;      // device time of the shooting (zero without timestamps)
};

// context and patches must outlive the call. specularFor (may be empty): the specular paths over
// each element mesh (extended form factors, element_rows.h), for the shots and the splits' rows.
ElementSolution solveElementsGpu(vk::Context& context, const PatchMesh& patches, const HemicubeSettings& hemicube,
                                 const ElementProblemFn& problemFor, const SolveOptions& solve,
                                 const ElementOptions& options, const ElementShooterGpuOptions& gpu = {},
                                 ElementGpuTimes* times = nullptr, const SpecularPathsFn& specularFor = {});

}  // namespace luz
