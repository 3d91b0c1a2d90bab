// How far one radiosity solution is from another, patch by patch and channel by channel, relative
// to the reference patch's own B: the measure the solver agreement tests use (a tolerance relative
// to max B, the emitter's, let a whole wall move unseen). Channels darker than a floor are compared
// against the floor instead, so a near-black channel's rounding does not dominate.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/problem.h"

namespace luz::test {

struct Disagreement {
    double worst = 0.0;  // max over patches and channels of |B - ref| / max(ref, floor)
    size_t patch = 0;
    int channel = 0;
};

inline Disagreement relativeDisagreement(const std::vector<glm::dvec3>& B, const std::vector<glm::dvec3>& reference,
                                         double floor) {
    Disagreement d;
    for (size_t i = 0; i < reference.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double e = std::abs(B[i][c] - reference[i][c]) / std::max(std::abs(reference[i][c]), floor);
            if (e > d.worst) d = {e, i, c};
        }
    return d;
}

// The near-black floor: 1 % of the mean, over the patches that emit nothing, of their brightest
// channel. A channel that dark is a hundredth of a typical surface, so an error of a few percent
// of it is a few 1e-4 of what the image shows around it.
inline double nearBlackFloor(const std::vector<glm::dvec3>& reference, const RadiosityProblem& problem) {
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < reference.size(); ++i)
        if (problem.emission[i] == glm::dvec3(0.0)) sum += std::max({reference[i].x, reference[i].y, reference[i].z}), ++count;
    return count ? 0.01 * sum / double(count) : 0.0;
}

// B with its indirect light (B - E - rho H_direct, H_direct = F E the emitters' first shot) scaled
// by 1 + change on the patches of `surface`: the mutation an agreement test must catch.
inline std::vector<glm::dvec3> withIndirectChanged(const std::vector<glm::dvec3>& B, const RadiosityProblem& problem,
                                                   const FormFactorMatrix& F, const PatchMesh& mesh, uint32_t surface,
                                                   double change) {
    std::vector<glm::dvec3> out = B;
    for (uint32_t i = 0; i < F.n; ++i) {
        if (mesh.patches[i].surface != surface) continue;
        glm::dvec3 direct(0.0);
        for (uint32_t j = 0; j < F.n; ++j) direct += double(F.at(i, j)) * problem.emission[j];
        const glm::dvec3 indirect = B[i] - problem.emission[i] - problem.rho[i] * direct;
        out[i] += change * indirect;
    }
    return out;
}

}  // namespace luz::test
