// The Gouraud pass's triangles from the patch mesh, three vertices of their own per triangle.
#include "render/raster_mesh.h"

#include <numbers>

namespace luz {

RasterMesh makeRasterMesh(const Scene& scene, const PatchMesh& mesh, std::span<const glm::dvec3> vertexRadiosity) {
    RasterMesh out;
    std::vector<float> emitter(mesh.vertices.size(), 0.0f);
    for (const PatchPolygon& p : mesh.polygons())
        if (scene.materials.at(mesh.patches[p.patch].material).emits())
            for (uint32_t k = 0; k < p.cornerCount; ++k) emitter[p.corners[k]] = 1.0f;
    const double invPi = 1.0 / std::numbers::pi;
    // Every triangle gets its own three vertices, in triangleIndices() order: the vertex shader
    // reads the triangle index and corner from gl_VertexIndex (the visibility buffer).
    const std::vector<uint32_t> corners = mesh.triangleIndices();
    out.vertices.resize(corners.size());
    out.indices.resize(corners.size());
    for (size_t i = 0; i < corners.size(); ++i) {
        const uint32_t v = corners[i];
        out.vertices[i] = {mesh.vertices[v], glm::vec3(vertexRadiosity[v] * invPi), emitter[v]};
        out.indices[i] = uint32_t(i);
    }
    return out;
}

}  // namespace luz
