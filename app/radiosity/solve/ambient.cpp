// The ambient term of progressive refinement with each patch's openness (see ambient.h).
#include "radiosity/solve/ambient.h"

#include <algorithm>

namespace luz {

std::vector<glm::dvec3> ambientIrradiance(const RadiosityProblem& problem, const std::vector<glm::dvec3>& unshot,
                                          const std::vector<double>& landing) {
    const size_t n = problem.size();
    double knownArea = 0.0, knownLanding = 0.0;
    for (size_t i = 0; i < landing.size() && i < n; ++i)
        if (landing[i] >= 0.0) knownArea += problem.area[i], knownLanding += landing[i] * problem.area[i];
    const double fallback = knownArea > 0.0 ? knownLanding / knownArea : 1.0;
    auto lambda = [&](size_t i) { return i < landing.size() && landing[i] >= 0.0 ? landing[i] : fallback; };
    double W = 0.0;
    glm::dvec3 landed(0.0), again(0.0);
    for (size_t i = 0; i < n; ++i) {
        const double l = lambda(i), a = problem.area[i];
        W += l * a;
        landed += l * unshot[i] * a;
        again += problem.rho[i] * (l * l * a);
    }
    std::vector<glm::dvec3> H(n, glm::dvec3(0.0));
    if (!(W > 0.0)) return H;
    // < 1: rho < 1 and lambda <= 1, or (surfaces both mirror and diffuse) lambda at most the rows'
    // bound, which sums the levels the cuts keep of what such a surface passes on, k^n with
    // rho + k <= 1, so rho lambda < 1. The guard keeps a row out of step with that finite.
    const glm::dvec3 h = glm::min(again / W, glm::dvec3(kAmbientMaxReflected));
    const glm::dvec3 ambient = (landed / W) / (glm::dvec3(1.0) - h);
    for (size_t i = 0; i < n; ++i) H[i] = lambda(i) * ambient;
    return H;
}

double ambientShare(const RadiosityProblem& problem, const std::vector<glm::dvec3>& H,
                    const std::vector<glm::dvec3>& displayed) {
    double maxAmbient = 0.0, maxB = 0.0;
    for (size_t i = 0; i < H.size(); ++i) {
        const glm::dvec3 a = problem.rho[i] * H[i];
        maxAmbient = std::max({maxAmbient, a.x, a.y, a.z});
    }
    for (const glm::dvec3& b : displayed) maxB = std::max({maxB, b.x, b.y, b.z});
    return maxB > 0.0 ? maxAmbient / maxB : 0.0;
}

double landingFraction(const float* receiverFactors, const std::vector<double>& receiverArea, double shooterArea,
                       double cap) {
    if (!(shooterArea > 0.0)) return 0.0;
    double delivered = 0.0;
    for (size_t j = 0; j < receiverArea.size(); ++j) delivered += double(receiverFactors[j]) * receiverArea[j];
    return std::clamp(delivered / shooterArea, 0.0, cap);
}

double landingFraction(const float* receiverFactors, const std::vector<double>& receiverArea, double shooterArea,
                       uint32_t channels, double cap) {
    if (channels != 3) return landingFraction(receiverFactors, receiverArea, shooterArea, cap);
    double sum = 0.0;
    for (size_t c = 0; c < 3; ++c)
        sum += landingFraction(receiverFactors + c * receiverArea.size(), receiverArea, shooterArea, cap);
    return sum / 3.0;
}

}  // namespace luz
