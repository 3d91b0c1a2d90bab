// Radiosity-sized data as the GPU solvers store it: one vec4 (float) or dvec4 (double, with
// --precision double) per patch, xyz used. Shared by the Jacobi and progressive GPU solvers.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace luz {

std::vector<char> packReal(const std::vector<glm::dvec3>& values, bool float64);
std::vector<glm::dvec3> unpackReal(const std::vector<char>& bytes, size_t count, bool float64);

}  // namespace luz
