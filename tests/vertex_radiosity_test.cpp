// Vertex radiosity for Gouraud shading (radiosity/mesh/vertex_radiosity.h): interior vertices the
// area-weighted mean of the patches sharing them, boundary vertices the linear fit extrapolated to
// them (Cohen, Greenberg, Immel & Brock 1986). Checked: a B linear over a surface is reproduced at
// every vertex, edges and corners included, on a quad grid and on a triangulated disc (the plain
// mean is half a patch off at the edges); a uniform B stays exact; a spike or a steep fall to zero
// at an edge stays within the clamp and never goes negative.
#include <gtest/gtest.h>

#include <cmath>

#include "radiosity/mesh/vertex_radiosity.h"
#include "support/patch_builder.h"

namespace luz {
namespace {

std::vector<glm::dvec3> linearB(const PatchMesh& mesh, glm::dvec3 base, glm::dvec3 slope) {
    std::vector<glm::dvec3> B;
    for (const Patch& p : mesh.patches) B.push_back(base + slope * double(p.centre.x));
    return B;
}

TEST(VertexRadiosity, ALinearBIsReproducedAtEveryVertexEdgesAndCornersIncluded) {
    // B = (1, 2, 3) + (2, 1, 0.5) x over a 6 x 6 grid on [0, 1]^2: the patch centres' B is the
    // field's value there (B linear, centres the centroids), so the vertex at x must read the field
    // at x. The mean of the patches sharing an edge vertex reads it half a patch inside: 1/12 x
    // slope off (0.17 on R), which the old rule gave.
    test::MeshBuilder b;
    b.grid({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 6);
    const glm::dvec3 base(1.0, 2.0, 3.0), slope(2.0, 1.0, 0.5);
    const std::vector<glm::dvec3> v = vertexRadiosity(b.mesh, linearB(b.mesh, base, slope));
    ASSERT_EQ(v.size(), b.mesh.vertices.size());
    for (size_t k = 0; k < v.size(); ++k) {
        const glm::dvec3 expected = base + slope * double(b.mesh.vertices[k].x);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[k][c], expected[c], 1e-6) << "vertex " << k << " channel " << c;
    }
}

TEST(VertexRadiosity, ALinearBOnATriangulatedDiscToo) {
    // A disc of triangles and trapezoids (unstructured at its rim), B linear in x: the rim's
    // vertices take the fit, exact for a linear field.
    test::MeshBuilder b;
    b.disc({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 24, 4);
    const glm::dvec3 base(2.0), slope(1.0);
    const std::vector<glm::dvec3> v = vertexRadiosity(b.mesh, linearB(b.mesh, base, slope));
    double worstRim = 0.0;
    for (size_t k = 0; k < v.size(); ++k) {
        const glm::vec3 p = b.mesh.vertices[k];
        if (std::fabs(glm::length(p) - 1.0f) > 1e-4f) continue;  // the rim
        worstRim = std::max(worstRim, std::fabs(v[k].x - (2.0 + double(p.x))));
    }
    EXPECT_LT(worstRim, 1e-6);
}

TEST(VertexRadiosity, UniformStaysExactAndEdgesStayWithinTheClamp) {
    test::MeshBuilder b;
    b.grid({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 5);
    std::vector<glm::dvec3> B(b.mesh.size(), glm::dvec3(3.0));
    for (const glm::dvec3& x : vertexRadiosity(b.mesh, B)) EXPECT_EQ(x, glm::dvec3(3.0));
    // A steep fall to zero towards the edge x = 0 (the fit would go below zero there): clamped at 0.
    for (size_t i = 0; i < B.size(); ++i) B[i] = glm::dvec3(b.mesh.patches[i].centre.x < 0.2f ? 0.01 : 10.0);
    for (const glm::dvec3& x : vertexRadiosity(b.mesh, B)) {
        EXPECT_GE(x.x, 0.0);
        EXPECT_LE(x.x, 10.0 + 0.5 * (10.0 - 0.01));
    }
    // One bright patch at a corner: its corner vertex stays within the patches' range widened by half.
    B.assign(b.mesh.size(), glm::dvec3(1.0));
    B[0] = glm::dvec3(100.0);
    const std::vector<glm::dvec3> v = vertexRadiosity(b.mesh, B);
    for (const glm::dvec3& x : v) {
        EXPECT_GE(x.x, 0.0);
        EXPECT_LE(x.x, 100.0 + 0.5 * 99.0);
    }
}

}  // namespace
}  // namespace luz
