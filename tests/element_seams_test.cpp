// Creases between element levels (radiosity/elements/element_display.h) on the Cornell box at 125 patches
// with --subdivide-threshold 0.05, where docs/elements.md saw them: along every big element's edge
// the drawn value is the line between the edge's ends at every depth of splitting (no dip or peak
// at a point a finer neighbour split twice), and the fan an element next to finer ones is drawn as
// bends no more than a plain element's two triangles do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <unordered_map>

#include "radiosity/elements/element_display.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

const ElementSolution& cornell125() {
    static const RadiositySolution r = [] {
        const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
        MeshingOptions meshing;
        meshing.maxPatches = 125;
        RadiositySettings s;
        s.hemicube = 128;
        s.elements.subdivision.threshold = 0.05;
        return solveRadiosityCpu(scene, meshScene(scene, meshing), s);
    }();
    return *r.elements;
}

double sum(const glm::dvec3& b) { return b.x + b.y + b.z; }

// Every vertex strictly inside a whole element edge a-b (split points of its halves included, at
// any depth) has the value (1 - t) B_a + t B_b at its parameter t along the edge, 1e-12 relative:
// the big element's fan and the fine elements meet on one straight ramp. Before, a point two
// splits down the edge kept its fine elements' mean (measured: B summed over channels 0.067 where
// the ramp gave 0.125).
TEST(ElementSeams, BigElementEdgesAreStraightRampsAtEveryDepth) {
    const ElementSolution& e = cornell125();
    const ElementMesh& m = e.elements;
    const std::vector<glm::dvec3> b = elementVertexRadiosity(m, e.elementRadiosity);
    size_t deep = 0, checked = 0;
    for (const Patch& p : m.mesh.patches) {
        if (p.extraCount > 0) continue;
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            const uint32_t a = p.corners[k], c = p.corners[(k + 1) % p.cornerCount];
            // Along a-c: each split point against the ramp between a and c.
            std::function<void(uint32_t, uint32_t, double, double, int)> check = [&](uint32_t u, uint32_t w, double tu, double tw, int depth) {
                const uint32_t mid = m.midpointOf(u, w);
                if (mid == ElementMesh::kNoVertex) return;
                const double t = 0.5 * (tu + tw);
                const glm::dvec3 ramp = (1.0 - t) * b[a] + t * b[c];
                for (int ch = 0; ch < 3; ++ch)
                    ASSERT_NEAR(b[mid][ch], ramp[ch], 1e-12 * std::max(1.0, ramp[ch])) << "vertex " << mid << " at depth " << depth;
                ++checked;
                deep += depth > 1;
                check(u, mid, tu, t, depth + 1);
                check(mid, w, t, tw, depth + 1);
            };
            check(a, c, 0.0, 1.0, 1);
        }
    }
    std::printf("%zu points inside big edges checked, %zu of them two or more splits down\n", checked, deep);
    EXPECT_GT(deep, 0u) << "the test needs a neighbour split twice along a big edge";
}

// The kink of the drawn shading across a drawn edge between two triangles of one element:
// |grad f_a - grad f_b| times the element's size (sqrt area) over the mean drawn B (f: B summed over
// channels), averaged over the edges inside elements drawn as fans (with hanging vertices) and
// inside plain quads (their diagonal). A fan's kinks may be no larger than a diagonal's: measured
// 0.024 against 0.045 (before: 0.17 against 0.051, the fans' spokes to the off-ramp points above
// being the visible creases).
TEST(ElementSeams, FansBendNoMoreThanPlainQuads) {
    const ElementSolution& e = cornell125();
    const ElementDisplay d = elementDisplay(e.elements, e.elementRadiosity);
    const std::vector<uint32_t> tri = d.mesh.triangleIndices(), owner = d.mesh.trianglePatches();
    double meanB = 0.0;
    for (const glm::dvec3& b : d.vertexRadiosity) meanB += sum(b);
    meanB /= double(d.vertexRadiosity.size());
    std::vector<glm::dvec3> grad(owner.size());
    for (size_t t = 0; t < owner.size(); ++t) {
        const glm::dvec3 p0(d.mesh.vertices[tri[3 * t]]), e1 = glm::dvec3(d.mesh.vertices[tri[3 * t + 1]]) - p0,
            e2 = glm::dvec3(d.mesh.vertices[tri[3 * t + 2]]) - p0, n = glm::cross(e1, e2);
        const double f0 = sum(d.vertexRadiosity[tri[3 * t]]), f1 = sum(d.vertexRadiosity[tri[3 * t + 1]]),
                     f2 = sum(d.vertexRadiosity[tri[3 * t + 2]]);
        // The gradient in the triangle's plane: grad . e1 = f1 - f0, grad . e2 = f2 - f0.
        grad[t] = ((f1 - f0) * glm::cross(e2, n) + (f2 - f0) * glm::cross(n, e1)) / glm::dot(n, n);
    }
    std::unordered_map<uint64_t, std::vector<uint32_t>> byEdge;
    for (size_t t = 0; t < owner.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = tri[3 * t + k], b = tri[3 * t + (k + 1) % 3];
            if (a > b) std::swap(a, b);
            byEdge[(uint64_t(a) << 32) | b].push_back(uint32_t(t));
        }
    double fan = 0.0, plain = 0.0;
    size_t fanEdges = 0, plainEdges = 0;
    for (const auto& [key, ts] : byEdge) {
        if (ts.size() != 2 || owner[ts[0]] != owner[ts[1]]) continue;
        const uint32_t i = owner[ts[0]];
        if (e.elements.mesh.patches[i].extraCount > 0) continue;  // a grouped element: not a drawing of ours
        const double kink = glm::length(grad[ts[0]] - grad[ts[1]]) * std::sqrt(double(e.elements.mesh.patches[i].area)) / meanB;
        if (d.mesh.patches[i].extraCount > 0) fan += kink, ++fanEdges;
        else plain += kink, ++plainEdges;
    }
    ASSERT_GT(fanEdges, 0u);
    ASSERT_GT(plainEdges, 0u);
    fan /= double(fanEdges), plain /= double(plainEdges);
    std::printf("kink inside fans %.3g (%zu edges), inside plain quads %.3g (%zu edges)\n", fan, fanEdges, plain, plainEdges);
    EXPECT_LE(fan, plain);
}

}  // namespace
}  // namespace luz
