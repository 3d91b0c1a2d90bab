// The radiosity without its direct light (raytrace/light/indirect_light.h), for --direct pixel:
// what is taken out of each patch or element must be the direct light its B holds, by the same
// estimator, or the indirect part R = B - E - rho H gains or loses light where the estimators
// differ (shadows, penumbrae, tiny elements).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "radiosity/mesh/contacts.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/light/indirect_light.h"
#include "scene/gltf_loader.h"
#include "support/element_support.h"
#include "support/shadow_scene.h"
#include "support/test_support.h"

namespace luz {
namespace {

// Progressive refinement with adaptive elements re-gathers its main senders' light by shadow rays
// at every element (element_split.h); the direct light taken back out for --direct pixel must be
// those rays' (ElementSolution::directRaySamples), not a hemicube at the light's centre, which
// sees a centimetre element in the penumbra through a cell or none and counts one it misses as
// lit. Measured here (13 000 elements on 185 patches): |B - rho H| over the floor sums to 0.76 %
// of its light by rays (one element's at most 10 % of the largest B: the 16 rays' noise), 23.5 %
// by the light's hemicube (one element 98 %); the indirect light left on the floor, which has
// none, 0.39 % of its light by rays and 10.1 % by the hemicube. On the Cornell box's floor by the
// short block the hemicube's estimate showed an 8 x 8 tile at 0.667 of the reference.
TEST(ElementDirectSplit, TheDirectLightTakenOutIsTheOneTheElementsHold) {
    const Scene scene = test::shadowScene();
    MeshingOptions m;
    m.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, m);
    const RadiositySettings settings = test::elementSettings(0.02, 4, 64);
    const RadiositySolution s = solveRadiosityCpu(scene, mesh, settings);
    ASSERT_TRUE(s.elements);
    const ElementSolution& e = *s.elements;
    ASSERT_GT(e.passes, 0u);
    ASSERT_GT(e.elements.size(), 2 * mesh.size()) << "nothing was split";
    ASSERT_GT(e.directRaySamples, 0u);

    const PatchMesh& elements = e.elements.mesh;
    const std::vector<glm::dvec3> rays =
        emitterIrradianceByRays(scene, mesh, elements, e.directRaySamples, sceneSegmentTest(scene));
    const std::vector<glm::dvec3> cube = emitterIrradiance(scene, elements, settings.hemicube);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, elements);
    auto mismatch = [&](const std::vector<glm::dvec3>& H, double& worst) {
        double off = 0.0, light = 0.0, top = 0.0;
        worst = 0.0;
        for (size_t i = 0; i < elements.size(); ++i) {
            if (problem.rho[i].x == 0.0) continue;  // the floor's elements only
            const double a = double(elements.patches[i].area), b = e.elementRadiosity[i].x;
            const double d = b - problem.rho[i].x * H[i].x;
            off += a * std::abs(d), light += a * b;
            top = std::max(top, b);
            worst = std::max(worst, std::abs(d));
        }
        worst /= top;
        return off / light;
    };
    double worstRays = 0.0, worstCube = 0.0;
    const double offRays = mismatch(rays, worstRays), offCube = mismatch(cube, worstCube);
    std::printf("%zu elements on %zu patches; |B - rho H| over the floor's light: rays %.4f (largest %.4f of max B), "
                "the light's hemicube %.4f (largest %.4f)\n",
                e.elements.size(), mesh.size(), offRays, worstRays, offCube, worstCube);
    EXPECT_LT(offRays, 0.02);
    EXPECT_LT(worstRays, 0.2);  // one element's: the 16 rays' noise (the B's estimate and this one's)

    // What --direct pixel shows of the floor is that indirect part: none here.
    const std::vector<glm::dvec3> R = elementRadiosityWithoutDirect(scene, mesh, e, settings.hemicube);
    const std::vector<glm::dvec3> byCube = radiosityWithoutDirect(scene, elements, e.elementRadiosity, e.elementEmission,
                                                                  e.elementMirroredShot, cube);
    double left = 0.0, leftByCube = 0.0, light = 0.0;
    for (size_t i = 0; i < elements.size(); ++i) {
        if (problem.rho[i].x == 0.0) continue;
        const double a = double(elements.patches[i].area);
        left += a * R[i].x, leftByCube += a * byCube[i].x;
        light += a * e.elementRadiosity[i].x;
    }
    std::printf("indirect left on the floor: %.4f of its light (by the light's hemicube %.4f)\n", left / light,
                leftByCube / light);
    EXPECT_LT(left / light, 0.01);
}

}  // namespace
}  // namespace luz
