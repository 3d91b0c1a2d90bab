// Helpers the patches-and-elements tests share: settings for an element solve, a patch's
// area-weighted mean over its elements, the largest component of a radiosity vector.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/element_solver.h"
#include "radiosity/solve/radiosity_cpu.h"

namespace luz::test {

// Subdivision at `threshold`, at most `levels` splits below a patch, hemicube resolution.
inline RadiositySettings elementSettings(double threshold, uint32_t levels, uint32_t hemicube,
                                         Solver solver = Solver::progressive) {
    RadiositySettings s;
    s.solver = solver;
    s.hemicube = hemicube;
    s.elements.subdivision.threshold = threshold;
    s.elements.subdivision.autoLevels = levels;
    return s;
}

// Area-weighted mean of patch p's elements' radiosity.
inline glm::dvec3 elementMean(const ElementSolution& e, uint32_t p) {
    glm::dvec3 sum(0.0);
    double area = 0.0;
    for (uint32_t i = e.elements.first[p]; i < e.elements.first[p + 1]; ++i) {
        sum += e.elementRadiosity[i] * double(e.elements.mesh.patches[i].area);
        area += double(e.elements.mesh.patches[i].area);
    }
    return sum / area;
}

inline double maxComponent(const std::vector<glm::dvec3>& v) {
    double m = 0.0;
    for (const auto& x : v) m = std::max({m, x.x, x.y, x.z});
    return m;
}

}  // namespace luz::test
