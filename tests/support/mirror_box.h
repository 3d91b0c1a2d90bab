// Closed boxes with mirror walls for the extended form factors' tests (radiosity/form_factors/specular_paths.h):
// the cube [0, 1]^3, inward normals, each face k x k patches; diffuse walls emit E and reflect
// rho, the mirror faces reflect k_r (metallic 1, roughness 0, base colour k_r) and emit nothing.
#pragma once

#include <numbers>
#include <vector>

#include "scene/materials.h"
#include "scene/scene.h"
#include "support/patch_builder.h"

namespace luz::test {

struct MirrorBox {
    Scene scene;
    PatchMesh mesh;
    uint32_t k = 0;
    // Face f (MeshBuilder::box's order: z = 0, z = 1, x = 0, x = 1, y = 0, y = 1) holds patches
    // [f k^2, (f + 1) k^2).
    bool mirror(uint32_t patch) const { return mesh.patches[patch].material == 1; }
};

// Lossless clear glass (transmission 1, roughness 0, base colour 1) of index ior.
inline GltfMaterialFactors clearGlass(float ior = 1.5f) {
    GltfMaterialFactors glass;
    glass.name = "glass";
    glass.baseColorFactor = glm::vec4(1.0f);
    glass.metallicFactor = 0.0f;
    glass.roughnessFactor = 0.0f;
    glass.transmission = 1.0f;
    glass.ior = ior;
    return glass;
}

// mirrorFaces: the faces (0..5) that are mirrors. kr per channel (a tinted metal: gold, copper).
inline MirrorBox mirrorBox(uint32_t k, float rho, float exitance, glm::vec3 kr, std::vector<uint32_t> mirrorFaces = {0}) {
    MirrorBox box;
    box.k = k;
    GltfMaterialFactors wall;
    wall.name = "wall";
    wall.baseColorFactor = glm::vec4(rho, rho, rho, 1.0f);
    wall.metallicFactor = 0.0f;
    wall.roughnessFactor = 1.0f;
    wall.emissiveFactor = glm::vec3(float(exitance / std::numbers::pi));  // E = pi L_e
    GltfMaterialFactors mirror;
    mirror.name = "mirror";
    mirror.baseColorFactor = glm::vec4(kr, 1.0f);
    mirror.metallicFactor = 1.0f;
    mirror.roughnessFactor = 0.0f;
    box.scene.materials = {mapMaterial(wall), mapMaterial(mirror)};
    box.scene.source = "mirror_box";
    MeshBuilder b;
    b.box(k);
    box.mesh = b.mesh;
    for (uint32_t f : mirrorFaces)
        for (uint32_t p = f * k * k; p < (f + 1) * k * k; ++p) box.mesh.patches[p].material = 1;
    return box;
}

// A closed slab 2 cm thick across the box at x = 0.5 (y and z 0.2 .. 0.8, its faces facing out),
// its patches of `material`: a pane of glass for the extended form factors' tests.
inline void addSlab(MirrorBox& box, uint32_t material) {
    MeshBuilder b;
    b.mesh = box.mesh;
    const size_t before = b.mesh.size();
    const float d = 0.02f, a = 0.6f;  // each face's normal is u x v, outwards
    b.grid({0.49f, 0.2f, 0.2f}, {0, 0, a}, {0, a, 0}, 3);  // x = 0.49, -x
    b.grid({0.51f, 0.2f, 0.2f}, {0, a, 0}, {0, 0, a}, 3);  // x = 0.51, +x
    b.grid({0.49f, 0.2f, 0.2f}, {d, 0, 0}, {0, 0, a}, 1);  // y = 0.2, -y
    b.grid({0.49f, 0.8f, 0.2f}, {0, 0, a}, {d, 0, 0}, 1);  // y = 0.8, +y
    b.grid({0.49f, 0.2f, 0.2f}, {0, a, 0}, {d, 0, 0}, 1);  // z = 0.2, -z
    b.grid({0.49f, 0.2f, 0.8f}, {d, 0, 0}, {0, a, 0}, 1);  // z = 0.8, +z
    box.mesh = b.mesh;
    for (size_t p = before; p < box.mesh.size(); ++p) box.mesh.patches[p].material = material;
}

inline MirrorBox mirrorBox(uint32_t k, float rho, float exitance, float kr, std::vector<uint32_t> mirrorFaces = {0}) {
    return mirrorBox(k, rho, exitance, glm::vec3(kr), std::move(mirrorFaces));
}

// The mirror faces made half mirror, half diffuse (metallic 0.5, base colour 0.5, roughness 0:
// k_r = 0.25, rho = 0.25) and emitting E = 1, as the walls do: with walls of rho 0.5 every surface
// returns half of what reaches it, a uniform light field (the diffuse walls' B = 2, the half
// mirrors' own 1 + 0.25 x 2 = 1.5).
inline void makeHalfMirrors(MirrorBox& box) {
    GltfMaterialFactors half;
    half.name = "half mirror";
    half.baseColorFactor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    half.metallicFactor = 0.5f;
    half.roughnessFactor = 0.0f;
    half.emissiveFactor = glm::vec3(float(1.0 / std::numbers::pi));  // E = pi L_e = 1
    box.scene.materials[1] = mapMaterial(half);
}

// Two 1 m square plates `gap` apart facing each other (z = 0 facing +z, z = gap facing -z), each
// k x k patches, smooth and partly metallic (base colour 1: k_r = metallic, rho = 1 - metallic),
// emitting E = 1, open at the sides: surfaces both mirror and diffuse that pass light back and
// forth (polished sheet metal), whose extended rows sum above 1.
inline MirrorBox facingPlates(uint32_t k, float gap, float metallic) {
    MirrorBox plates = mirrorBox(1, 0.5f, 1.0f, 1.0f);
    MeshBuilder b;
    b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), k);
    b.grid(glm::vec3(0, 0, gap), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), k);
    plates.mesh = b.mesh;
    plates.k = k;
    for (auto& p : plates.mesh.patches) p.material = 1;
    GltfMaterialFactors polished;
    polished.name = "polished";
    polished.baseColorFactor = glm::vec4(1.0f);
    polished.metallicFactor = metallic;
    polished.roughnessFactor = 0.0f;
    polished.emissiveFactor = glm::vec3(float(1.0 / std::numbers::pi));  // E = pi L_e = 1
    plates.scene.materials[1] = mapMaterial(polished);
    return plates;
}

}  // namespace luz::test
