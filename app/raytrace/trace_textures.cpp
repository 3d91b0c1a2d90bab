// Texture coordinates and irradiance on a TraceScene's textured triangles (see trace_textures.h).
#include "raytrace/trace_textures.h"

#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

void addTraceTextures(TraceScene& trace, const Scene& scene, const PatchMesh& mesh,
                      std::span<const glm::dvec3> vertexIrradiance) {
    if (mesh.texturing.empty() || vertexIrradiance.empty()) return;
    if (vertexIrradiance.size() != mesh.vertices.size())
        throw Error(strf("ray pass: %zu vertex irradiances for %zu patch-mesh vertices", vertexIrradiance.size(),
                         mesh.vertices.size()));
    trace.textures = makeTexturePack(scene);
    trace.triangleTexture.assign(trace.size(), TraceScene::kUntextured);
    trace.cornerUv.assign(3 * size_t(trace.size()), glm::vec4(0.0f));
    const PatchTexturing& tx = mesh.texturing;
    const double invPi = 1.0 / std::numbers::pi;
    // Triangles in PatchMesh::triangleIndices() order: per patch, per polygon, (0 1 2) then (0 2 3).
    size_t triangle = 0, polygonIndex = 0;
    for (uint32_t i = 0; i < mesh.size(); ++i)
        for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k, ++polygonIndex) {
            const PatchPolygon p = mesh.polygon(i, k);
            const uint32_t triangles = p.cornerCount == 4 ? 2 : 1;
            if (!tx.textured[i]) {
                triangle += triangles;
                continue;
            }
            for (uint32_t t = 0; t < triangles; ++t, ++triangle) {
                const uint32_t corners[3] = {0, t == 0 ? 1u : 2u, t == 0 ? 2u : 3u};
                trace.triangleTexture[triangle] = mesh.patches[i].material;
                for (uint32_t c = 0; c < 3; ++c) {
                    const uint32_t at = corners[c];
                    trace.cornerRadiance[3 * triangle + c] = glm::vec3(vertexIrradiance[p.corners[at]] * invPi);
                    trace.cornerUv[3 * triangle + c] = glm::vec4(tx.baseUv[polygonIndex][at], tx.emissiveUv[polygonIndex][at]);
                }
            }
        }
    if (triangle != trace.size())
        throw Error(strf("ray pass: %zu patch-mesh triangles for a trace scene of %u", triangle, trace.size()));
}

}  // namespace luz
