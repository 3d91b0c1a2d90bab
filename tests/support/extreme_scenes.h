// Hand-built scenes for the stability tests (issue 7 item 4): areas six orders of magnitude
// apart, a 1e-4 m gap, and the furnace problem on any mesh.
#pragma once

#include <numbers>

#include "radiosity/solve/problem.h"
#include "support/patch_builder.h"

namespace luz::test {

// A closed 10 m box centred on the origin whose faces are single 100 m^2 patches (0..5), and at
// its centre a double-sided 1 cm x 1 cm plate (1e-4 m^2 per side): patch 6 faces +y, patch 7 -y.
// With gap > 0, a second such plate `gap` metres below it: 8 faces +y (towards 7), 9 faces -y.
inline PatchMesh platesInABox(float gap) {
    MeshBuilder b;
    b.box(glm::vec3(-5.0f), 10.0f, 1, true);
    const float h = 0.005f;
    auto plate = [&](float y) {
        const glm::vec3 o(-h, y, -h), u(2 * h, 0, 0), w(0, 0, 2 * h);
        b.grid(o, w, u, 1);  // normal +y
        b.grid(o, u, w, 1);  // normal -y
    };
    plate(0.0f);
    if (gap > 0.0f) plate(-gap);
    return b.mesh;
}

// Every patch emits E = pi (L_e = 1) and reflects rho: B = pi / (1 - rho) when F's rows sum to 1.
inline RadiosityProblem furnaceProblem(const PatchMesh& mesh, double rho) {
    RadiosityProblem p;
    for (const auto& patch : mesh.patches) {
        p.emission.push_back(glm::dvec3(std::numbers::pi));
        p.rho.push_back(glm::dvec3(rho));
        p.area.push_back(patch.area);
    }
    return p;
}

}  // namespace luz::test
