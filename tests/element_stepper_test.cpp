// The patches-and-elements solve in slices (radiosity/elements/element_stepper.h) and its split pass on its
// own (radiosity/elements/element_split.h): slicing changes nothing (the same shots, splits and B, bit for
// bit, as solveElements), the mesh version says when the elements changed, and a split shares out
// what the parents received whatever found that light.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "radiosity/elements/element_split.h"
#include "radiosity/elements/element_stepper.h"
#include "radiosity/mesh/mesher.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

struct Cornell {
    Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    PatchMesh mesh;
    ElementOptions options;
    SolveOptions solve;
    ElementProblemFn problemFor;
    Cornell() {
        MeshingOptions meshing;
        meshing.maxPatches = 100;
        mesh = meshScene(scene, meshing);
        options.subdivision.threshold = 0.05;
        options.subdivision.autoLevels = 2;
        problemFor = [this](PatchMesh& elements) { return RadiosityProblem::fromScene(scene, elements); };
    }
    std::unique_ptr<ElementRowSource> rows() const {
        HemicubeSettings h;
        h.resolution = 32;
        return cpuElementRows(mesh, h);
    }
};

// One shot per step (as a window's slices at their smallest) ends where solveElements ends: the
// same elements, shots, rows and element B, exactly (the same arithmetic in the same order). On
// the way the image is shown unconverged (steps before done), and the element count changes (it
// only grows) exactly when the mesh version does, which ends at the passes that split something.
TEST(ElementStepper, OneShotPerStepEndsExactlyWhereSolveElementsEnds) {
    const Cornell c;
    const auto wholeRows = c.rows();
    const ElementSolution whole = solveElements(c.mesh, *wholeRows, c.problemFor, c.solve, c.options);
    ASSERT_GT(whole.passes, 0u) << "the test needs splits";

    const auto slicedRows = c.rows();
    ElementStepper stepper(c.mesh, *slicedRows, c.problemFor, c.solve, c.options);
    EXPECT_EQ(stepper.elements().size(), c.mesh.size()) << "it starts with one element per patch";
    EXPECT_FALSE(stepper.done());
    uint64_t steps = 0, version = stepper.meshVersion();
    size_t elements = stepper.elements().size();
    while (!stepper.done()) {
        stepper.step(1);
        ++steps;
        if (stepper.meshVersion() != version) {
            EXPECT_GT(stepper.meshVersion(), version);
            EXPECT_GT(stepper.elements().size(), elements);
            version = stepper.meshVersion();
            elements = stepper.elements().size();
        } else {
            EXPECT_EQ(stepper.elements().size(), elements) << "the elements changed without a new mesh version";
        }
        ASSERT_LT(steps, 100000u);
    }
    EXPECT_GT(steps, whole.result.iterations / 2) << "shown between shots";
    EXPECT_EQ(version, whole.passes);
    const ElementSolution sliced = stepper.solution();
    EXPECT_EQ(sliced.passes, whole.passes);
    EXPECT_EQ(sliced.result.iterations, whole.result.iterations);
    EXPECT_EQ(sliced.rowsMade, whole.rowsMade);
    ASSERT_EQ(sliced.elements.size(), whole.elements.size());
    for (size_t i = 0; i < whole.elements.size(); ++i) ASSERT_EQ(sliced.elementRadiosity[i], whole.elementRadiosity[i]) << i;
    for (size_t p = 0; p < c.mesh.size(); ++p) ASSERT_EQ(sliced.result.radiosity[p], whole.result.radiosity[p]) << p;
    EXPECT_EQ(sliced.result.history, whole.result.history);
}

// The split on its own, given light that no shooter found: every element receives rho times a
// uniform irradiance H0 plus a ramp along x (so some split), and each patch "sent" its area mean.
// Without main senders to re-gather from (regatherCover 0) the children share out their parent's
// light: their area mean of what they received is their parent's (1e-12 relative), and where E
// and rho do not vary within a patch (this scene) no patch's radiosity changes (patchChange 1e-12).
TEST(ElementSplit, ChildrenShareOutWhatTheirParentReceived) {
    const Cornell c;
    const auto rows = c.rows();
    ElementMesh elements = makeElements(c.mesh);
    RadiosityProblem element = c.problemFor(elements.mesh);
    rows->reset(elements);
    RadiosityProblem patch = patchProblemOf(elements, element);
    std::vector<glm::dvec3> received(elements.size());
    for (size_t i = 0; i < received.size(); ++i)
        received[i] = element.rho[i] * (1.0 + 4.0 * double(std::abs(elements.mesh.patches[i].centre.x)));
    const std::vector<glm::dvec3> before = received;
    std::vector<glm::dvec3> sent(c.mesh.size());
    for (size_t p = 0; p < sent.size(); ++p) sent[p] = element.emission[p] + received[p];
    ElementOptions options = c.options;
    options.subdivision.threshold = 0.01;
    options.regatherCover = 0.0;
    const SplitPass pass = splitAndShare({elements, element, patch, received}, sent, *rows, c.problemFor, options);
    ASSERT_GT(pass.elementsSplit, 0u);
    ASSERT_EQ(pass.origin.size(), elements.size());
    ASSERT_EQ(received.size(), elements.size());
    EXPECT_EQ(pass.regatherRows, 0u);
    std::vector<glm::dvec3> sum(before.size(), glm::dvec3(0.0));
    std::vector<double> area(before.size(), 0.0);
    for (size_t i = 0; i < elements.size(); ++i) {
        sum[pass.origin[i]] += received[i] * element.area[i];
        area[pass.origin[i]] += element.area[i];
    }
    for (size_t i = 0; i < before.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            ASSERT_NEAR(sum[i][ch] / area[i], before[i][ch], 1e-12 * std::max(1.0, before[i][ch])) << "element " << i;
    for (const glm::dvec3& d : pass.patchChange)
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(d[ch], 0.0, 1e-12);
}

}  // namespace
}  // namespace luz
