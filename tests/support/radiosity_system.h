// A shipped scene meshed and its hemicube matrix computed on the CPU: the shared starting point of
// the solver tests, plus the validated Vulkan context options every GPU test uses.
#pragma once

#include <string>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/problem.h"
#include "scene/scene.h"
#include "vk/context.h"

namespace luz::test {

struct RadiositySystem {
    Scene scene;
    PatchMesh mesh;
    RadiosityProblem problem;
    FormFactorMatrix F;
};

// scenes/<name> with about `patches` patches and the CPU hemicube matrix at `hemicube`.
RadiositySystem makeRadiositySystem(const std::string& name, uint32_t patches, uint32_t hemicube);

// The environment's options with validation forced on (a missing layer throws, never skipped).
vk::ContextOptions validatedContext();

}  // namespace luz::test
