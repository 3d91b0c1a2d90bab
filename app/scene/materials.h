// glTF metallic-roughness materials mapped to luz's ideal diffuse / ideal specular model
// (CONVENTIONS.md, "Materials"), and the Fresnel reflectance the ray pass weights by.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace luz {

struct GltfMaterialFactors {
    std::string name;
    glm::vec4 baseColorFactor{1.0f};
    float metallicFactor = 1.0f;
    float roughnessFactor = 1.0f;
    glm::vec3 emissiveFactor{0.0f};
    float emissiveStrength = 1.0f;  // KHR_materials_emissive_strength
    float transmission = 0.0f;      // KHR_materials_transmission
    float ior = 1.5f;               // KHR_materials_ior
    bool doubleSided = false;
};

// Roughness below this is an ideal mirror or smooth dielectric.
constexpr float kSmoothRoughness = 0.2f;
// No real surface reflects all light, and at rho = 1 a closed scene has no solution.
constexpr float kMaxDiffuseReflectance = 0.999f;

// Throws luz::Error("material '<name>': ...") for a factor outside its glTF range or not finite.
// Warns once for rough transmission (not modelled) and for a clamped rho.
Material mapMaterial(const GltfMaterialFactors& factors);

// Exact unpolarised Fresnel reflectance of a dielectric boundary, light arriving at cosine cosI
// from the side of index etaI into index etaT; 1 under total internal reflection.
float fresnelDielectric(float cosI, float etaI, float etaT);

}  // namespace luz
