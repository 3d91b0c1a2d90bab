// glTF metallic-roughness factors mapped to luz's ideal diffuse / ideal specular model
// (CONVENTIONS.md, "Materials"), and exact unpolarised dielectric Fresnel reflectance.
#include "scene/materials.h"

#include "shared/ray_math.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"

namespace luz {
namespace {

void checkUnit(const std::string& material, const std::string& field, float value) {
    if (!std::isfinite(value))
        throw Error(strf("material '%s': %s is not finite (%g)", material.c_str(), field.c_str(), double(value)));
    if (value < 0.0f || value > 1.0f)
        throw Error(strf("material '%s': %s = %g is outside [0, 1]", material.c_str(), field.c_str(),
                         double(value)));
}

void validate(const GltfMaterialFactors& f) {
    for (int i = 0; i < 4; ++i) checkUnit(f.name, strf("baseColorFactor[%d]", i), f.baseColorFactor[i]);
    checkUnit(f.name, "metallicFactor", f.metallicFactor);
    checkUnit(f.name, "roughnessFactor", f.roughnessFactor);
    for (int i = 0; i < 3; ++i) checkUnit(f.name, strf("emissiveFactor[%d]", i), f.emissiveFactor[i]);
    checkUnit(f.name, "transmissionFactor", f.transmission);
    if (!std::isfinite(f.emissiveStrength) || f.emissiveStrength < 0.0f)
        throw Error(strf("material '%s': emissiveStrength = %g must be finite and >= 0", f.name.c_str(),
                         double(f.emissiveStrength)));
    if (!std::isfinite(f.ior) || f.ior < 1.0f)
        throw Error(strf("material '%s': ior = %g must be finite and >= 1", f.name.c_str(), double(f.ior)));
}

}  // namespace

Material mapMaterial(const GltfMaterialFactors& f) {
    validate(f);
    Material m;
    m.name = f.name;
    m.baseColor = glm::vec3(f.baseColorFactor);
    m.metallic = f.metallicFactor;
    m.roughness = f.roughnessFactor;
    m.transmission = f.transmission;
    m.ior = f.ior;
    m.doubleSided = f.doubleSided;
    m.emittedRadiance = f.emissiveFactor * f.emissiveStrength;

    const glm::vec3 c = m.baseColor;
    const float metal = f.metallicFactor;
    const float t = f.transmission;
    if (f.roughnessFactor < kSmoothRoughness) {
        m.rho = c * (1.0f - metal) * (1.0f - t);
        m.metalReflectance = metal * c;
        m.dielectricWeight = (1.0f - metal) * t;
        m.transmissionTint = c;
    } else {
        m.rho = c * (1.0f - t);
        if (t > 0.0f)
            log::warnOnce("rough-transmission:" + f.name,
                          strf("material '%s': rough transmission is not modelled (its transmitted light is "
                               "dropped)",
                               f.name.c_str()));
    }

    if (m.rho.r > kMaxDiffuseReflectance || m.rho.g > kMaxDiffuseReflectance || m.rho.b > kMaxDiffuseReflectance) {
        log::warnOnce("rho-clamp:" + f.name,
                      strf("material '%s': diffuse reflectance (%g, %g, %g) clamped to %g", f.name.c_str(),
                           double(m.rho.r), double(m.rho.g), double(m.rho.b), double(kMaxDiffuseReflectance)));
        m.rho = glm::min(m.rho, glm::vec3(kMaxDiffuseReflectance));
    }
    return m;
}

float fresnelDielectric(float cosI, float etaI, float etaT) {
    if (!std::isfinite(cosI) || !std::isfinite(etaI) || !std::isfinite(etaT) || etaI <= 0.0f || etaT <= 0.0f)
        return 1.0f;
    return shared::fresnelDielectricExact(cosI, etaI, etaT);  // the GPU tracer runs the same code
}

}  // namespace luz
