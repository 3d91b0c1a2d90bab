// The ray pass's flat scene arrays from a patch mesh (two-pass method, Wallace, Cohen & Greenberg 1987).
#include "raytrace/trace_scene.h"

#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

TraceScene makeTraceScene(std::span<const Material> materials, const PatchMesh& mesh,
                          std::span<const glm::vec3> vertexRadiance) {
    if (vertexRadiance.size() != mesh.vertices.size())
        throw Error(strf("ray pass: %zu vertex radiances for %zu patch-mesh vertices", vertexRadiance.size(),
                         mesh.vertices.size()));
    TraceScene s;
    s.materials.assign(materials.begin(), materials.end());
    const std::vector<uint32_t> indices = mesh.triangleIndices();
    const std::vector<uint32_t> patches = mesh.trianglePatches();
    const size_t n = patches.size();
    s.triangles.corners.resize(3 * n);
    s.triangles.flags.resize(n);
    s.triangleMaterial.resize(n);
    s.triangleObject.resize(n);
    s.cornerRadiance.resize(3 * n);
    for (size_t t = 0; t < n; ++t) {
        const Patch& p = mesh.patches[patches[t]];
        if (p.material >= materials.size())
            throw Error(strf("ray pass: patch %u has material %u of %zu", patches[t], p.material, materials.size()));
        for (size_t k = 0; k < 3; ++k) {
            const uint32_t v = indices[3 * t + k];
            s.triangles.corners[3 * t + k] = mesh.vertices[v];
            s.cornerRadiance[3 * t + k] = vertexRadiance[v];
        }
        s.triangles.flags[t] = materials[p.material].doubleSided ? kFrontOnly : 0u;
        s.triangleMaterial[t] = p.material;
        s.triangleObject[t] = p.surface;
    }
    return s;
}

TraceScene makeTraceScene(const Scene& scene, const PatchMesh& mesh, std::span<const glm::vec3> vertexRadiance) {
    TraceScene s = makeTraceScene(scene.materials, mesh, vertexRadiance);
    s.shading = shadingNormalsFor(scene, s.triangles, s.triangleMaterial);
    return s;
}

std::vector<glm::vec3> radianceFromRadiosity(std::span<const glm::dvec3> vertexRadiosity) {
    std::vector<glm::vec3> out(vertexRadiosity.size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = glm::vec3(vertexRadiosity[i] / std::numbers::pi);
    return out;
}

}  // namespace luz
