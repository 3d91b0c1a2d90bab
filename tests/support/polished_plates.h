// The polished half-metal plates of the extended form factors' tests (mirror_box.h, facingPlates:
// metallic 0.45, base colour 1, 2 cm apart, 2 x 2 patches each): surfaces both mirror and diffuse
// whose rows sum to 1.78, with B near 50 times E. A converged solve to hold the defaults to, and
// how far a solve is from it.
#pragma once

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "support/mirror_box.h"

namespace luz::test {

inline MirrorBox polishedPlates() { return facingPlates(2, 0.02f, 0.45f); }

// luz's defaults but the hemicube (32: 8 patches), over elements where threshold > 0.
inline RadiositySettings polishedPlatesSettings(double threshold) {
    RadiositySettings settings;
    settings.hemicube = 32;
    settings.elements.subdivision.threshold = threshold;
    return settings;
}

// The answer those settings converge to on the CPU: Jacobi over patches, progressive refinement
// over elements, to 1e-7.
inline RadiositySolution convergedPolishedPlates(const MirrorBox& plates, RadiositySettings settings) {
    settings.solver = settings.elements.subdivision.threshold > 0.0 ? Solver::progressive : Solver::jacobi;
    settings.solve.tolerance = 1e-7;
    settings.solve.maxIterations = 1'000'000;
    return solveRadiosityCpu(plates.scene, plates.mesh, settings);
}

// check(settings, exact) over patches and over elements (threshold 0.1), exact converged.
template <class Check>
void forPolishedPlatesCases(const MirrorBox& plates, Check check) {
    for (const double threshold : {0.0, 0.1}) {
        SCOPED_TRACE(threshold);
        const RadiositySettings settings = polishedPlatesSettings(threshold);
        const RadiositySolution exact = convergedPolishedPlates(plates, settings);
        ASSERT_TRUE(exact.result.converged) << exact.result.message;
        check(settings, exact);
    }
}

// The worst patch's B relative to the converged one's (elements: each patch's mean), after
// expecting every patch and element within the solve's physical bound.
inline double polishedPlatesDeviation(const MirrorBox& plates, const RadiositySolution& r,
                                      const RadiositySolution& exact) {
    const SolveResult& s = r.result;
    EXPECT_NO_THROW(checkPhysicalBounds(s.radiosity, r.bound, s.errorBound, "plates", "test", "patch"));
    if (r.elements)
        EXPECT_NO_THROW(checkPhysicalBounds(r.elements->elementRadiosity, r.bound, s.errorBound, "plates", "test", "element"));
    double worst = 0.0;
    for (size_t i = 0; i < plates.mesh.size(); ++i)
        worst = std::max(worst, std::abs(s.radiosity[i].x / exact.result.radiosity[i].x - 1.0));
    std::printf("  %s: B %.3f for %.3f (worst patch %.4f off), %s\n", s.solver.c_str(), s.radiosity[0].x,
                exact.result.radiosity[0].x, worst, s.message.c_str());
    return worst;
}

}  // namespace luz::test
