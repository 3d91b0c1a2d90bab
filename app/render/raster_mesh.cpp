// The Gouraud pass's triangles from the patch mesh.
#include "render/raster_mesh.h"

#include <numbers>

namespace luz {

RasterMesh makeRasterMesh(const Scene& scene, const PatchMesh& mesh, std::span<const glm::dvec3> vertexRadiosity) {
    RasterMesh out;
    out.vertices.resize(mesh.vertices.size());
    std::vector<float> emitter(mesh.vertices.size(), 0.0f);
    for (const PatchPolygon& p : mesh.polygons())
        if (scene.materials.at(mesh.patches[p.patch].material).emits())
            for (uint32_t k = 0; k < p.cornerCount; ++k) emitter[p.corners[k]] = 1.0f;
    const double invPi = 1.0 / std::numbers::pi;
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
        out.vertices[v] = {mesh.vertices[v], glm::vec3(vertexRadiosity[v] * invPi), emitter[v]};
    out.indices = mesh.triangleIndices();
    return out;
}

}  // namespace luz
