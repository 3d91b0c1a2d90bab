// Radiosity-sized data as the GPU solvers store it: one vec4 (float) or dvec4 (double, with
// --precision double) per patch, xyz used. Shared by the Jacobi and progressive GPU solvers.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace luz {

std::vector<char> packReal(const std::vector<glm::dvec3>& values, bool float64);
std::vector<glm::dvec3> unpackReal(const std::vector<char>& bytes, size_t count, bool float64);

// A Jacobi sweep's residual from its mapped residual buffer: two uints, the float bits of the
// largest change and of the largest B (the shaders' atomicMax over non-negative floats), as
// max change / max B (CONVENTIONS.md). Shared by the patch and the element sweeps.
double sweepResidual(const void* mapped);

}  // namespace luz
