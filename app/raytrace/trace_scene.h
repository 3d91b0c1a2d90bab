// The ray pass's scene: patch-mesh triangles, materials, I_local = B / pi (Wallace et al. 1987 two-pass).
// Whitted 1980's local term is the radiosity solution, interpolated over each triangle.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/accel/ray.h"
#include "raytrace/shading_normals.h"
#include "scene/scene.h"
#include "scene/texture_pack.h"

namespace luz {

// Flat arrays, one entry per triangle of PatchMesh::triangleIndices() (same order), so the GPU twin
// can upload them as they are.
struct TraceScene {
    TriangleSoup triangles;                 // world space; kFrontOnly on doubleSided materials
    std::vector<uint32_t> triangleMaterial;  // index into materials
    std::vector<uint32_t> triangleObject;    // patch-mesh surface: the objects `none` boxes
    std::vector<glm::vec3> cornerRadiance;   // 3 per triangle: I_local = B / pi at the corners
    std::vector<Material> materials;
    std::vector<PunctualLight> lights;      // KHR_lights_punctual: highlights at specular hits (may be empty)

    // Textured triangles (raytrace/trace_textures.h) show what the raster pass shows there, the
    // interpolated irradiance / pi (cornerRadiance holds H / pi on them) times the texel's
    // reflectance plus the texel's emission, so reflections keep texture detail finer than the
    // patches. All three are empty when nothing is textured.
    static constexpr uint32_t kUntextured = 0xffffffffu;
    TexturePack textures;
    std::vector<uint32_t> triangleTexture;  // TexturePack material per triangle, or kUntextured
    std::vector<glm::vec4> cornerUv;        // 3 per triangle: base colour uv (xy), emissive uv (zw)

    // Shading normals of curved specular triangles (raytrace/shading_normals.h); empty: flat facets.
    ShadingNormalTable shading;

    uint32_t size() const { return triangles.size(); }
    // I_local at barycentrics (u, v) of corners 1 and 2, plus the reflected part of a direct
    // irradiance computed at that point (`--direct pixel`, whose cornerRadiance then holds the
    // solution without its direct light): rho H / pi, the texel's rho on textured triangles.
    glm::vec3 localRadiance(uint32_t triangle, float u, float v, const glm::vec3& directIrradianceOverPi = glm::vec3(0.0f)) const {
        const size_t first = 3 * size_t(triangle);
        const glm::vec3* c = &cornerRadiance[first];
        const glm::vec3 local = (1.0f - u - v) * c[0] + u * c[1] + v * c[2];
        if (triangleTexture.empty() || triangleTexture[triangle] == kUntextured)
            return local + materials[triangleMaterial[triangle]].rho * directIrradianceOverPi;
        const glm::vec4 uv = (1.0f - u - v) * cornerUv[first] + u * cornerUv[first + 1] + v * cornerUv[first + 2];
        return texturedRadiance(textures, triangleTexture[triangle], glm::vec2(uv), glm::vec2(uv.z, uv.w),
                                local + directIrradianceOverPi);
    }
    // Whether direct light at this triangle's points reflects (diffuse reflectance, or a texture).
    bool diffuse(uint32_t triangle) const {
        return materials[triangleMaterial[triangle]].rho != glm::vec3(0.0f) ||
               (!triangleTexture.empty() && triangleTexture[triangle] != kUntextured);
    }
};

// vertexRadiance: I_local per PatchMesh vertex (radiosity / pi). Throws luz::Error on a size
// mismatch or a material index out of range.
TraceScene makeTraceScene(std::span<const Material> materials, const PatchMesh& mesh,
                          std::span<const glm::vec3> vertexRadiance);

// The same, with the shading normals of the scene's curved specular surfaces (their glTF NORMALs)
// carried onto the patch mesh's triangles: what luz render and luz view trace.
TraceScene makeTraceScene(const Scene& scene, const PatchMesh& mesh, std::span<const glm::vec3> vertexRadiance);

// Vertex radiosity B (exitance, as vertexRadiosity() gives it) to radiance B / pi.
std::vector<glm::vec3> radianceFromRadiosity(std::span<const glm::dvec3> vertexRadiosity);

}  // namespace luz
