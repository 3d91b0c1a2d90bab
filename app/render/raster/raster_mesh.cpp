// The Gouraud pass's triangles (three vertices of their own per triangle) and textures from the patch mesh.
#include "render/raster/raster_mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/mesh/vertex_radiosity.h"

namespace luz {

std::vector<glm::dvec3> patchIrradiance(const PatchMesh& mesh, std::span<const glm::dvec3> radiosity,
                                        std::span<const float> emissionScale) {
    std::vector<glm::dvec3> out(radiosity.begin(), radiosity.end());
    if (mesh.texturing.empty()) return out;
    for (size_t i = 0; i < mesh.size() && i < out.size(); ++i) {
        if (!mesh.texturing.textured[i]) continue;
        const glm::dvec3 rho(mesh.texturing.reflectance[i]);
        const uint32_t m = mesh.patches[i].material;
        const double scale = m < emissionScale.size() ? double(emissionScale[m]) : 1.0;
        const glm::dvec3 reflected = radiosity[i] - glm::dvec3(mesh.texturing.emittedRadiance[i]) * (std::numbers::pi * scale);
        for (int c = 0; c < 3; ++c) out[i][c] = rho[c] > 0.0 ? std::max(0.0, reflected[c]) / rho[c] : 0.0;
    }
    return out;
}

std::vector<glm::dvec3> texturedVertexIrradiance(const PatchMesh& mesh, std::span<const glm::dvec3> radiosity,
                                                 std::span<const float> emissionScale) {
    if (mesh.texturing.empty()) return {};
    return vertexRadiosity(mesh, patchIrradiance(mesh, radiosity, emissionScale));
}

void scaleTextureEmission(TexturePack& pack, std::span<const glm::vec4> original, std::span<const float> emissionScale) {
    for (size_t m = 0; 3 * m + 1 < original.size() && 3 * m + 1 < pack.materials.size(); ++m) {
        const float scale = m < emissionScale.size() ? emissionScale[m] : 1.0f;
        pack.materials[3 * m + 1] = original[3 * m + 1] * scale;
    }
}

RasterMesh makeRasterMesh(const Scene& scene, const PatchMesh& mesh, std::span<const glm::dvec3> vertexRadiosity,
                          std::span<const glm::dvec3> vertexIrradiance, bool packTextures) {
    RasterMesh out;
    std::vector<float> emitter(mesh.vertices.size(), 0.0f);
    for (const PatchPolygon& p : mesh.polygons())
        if (scene.materials.at(mesh.patches[p.patch].material).emits())
            for (uint32_t k = 0; k < p.cornerCount; ++k) emitter[p.corners[k]] = 1.0f;
    const double invPi = 1.0 / std::numbers::pi;
    const bool textured = !mesh.texturing.empty() && vertexIrradiance.size() == mesh.vertices.size();
    if (textured && packTextures) out.textures = makeTexturePack(scene);
    // Every triangle gets its own three vertices, in triangleIndices() order: the vertex shader
    // reads the triangle index and corner from gl_VertexIndex (the visibility buffer).
    out.vertices.reserve((mesh.size() + mesh.extraPolygons.size()) * 6);
    size_t polygonIndex = 0;  // into the per-polygon texture coordinates
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        const bool own = textured && mesh.texturing.textured[i];
        for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k, ++polygonIndex) {
            const PatchPolygon p = mesh.polygon(i, k);
            auto corner = [&](uint32_t c) {
                const uint32_t v = p.corners[c];
                RasterVertex r{mesh.vertices[v], glm::vec3((own ? vertexIrradiance[v] : vertexRadiosity[v]) * invPi),
                               emitter[v]};
                if (own) {  // irradiance / pi: the fragment stage multiplies by the texel's rho
                    r.baseUv = mesh.texturing.baseUv[polygonIndex][c];
                    r.emissiveUv = mesh.texturing.emissiveUv[polygonIndex][c];
                    r.material = mesh.patches[i].material;
                }
                out.indices.push_back(uint32_t(out.vertices.size()));
                out.vertices.push_back(r);
            };
            corner(0), corner(1), corner(2);
            if (p.cornerCount == 4) corner(0), corner(2), corner(3);
        }
    }
    return out;
}

}  // namespace luz
