// glTF factors to luz materials per CONVENTIONS.md ("Materials"), and exact dielectric Fresnel.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/materials.h"

namespace luz {
namespace {

GltfMaterialFactors factors(const std::string& name, glm::vec3 c, float m, float r, float t = 0.0f) {
    GltfMaterialFactors f;
    f.name = name;
    f.baseColorFactor = glm::vec4(c, 1.0f);
    f.metallicFactor = m;
    f.roughnessFactor = r;
    f.transmission = t;
    return f;
}

void expectNear(glm::vec3 actual, glm::vec3 expected, const std::string& what) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], 1e-6f) << what << " channel " << i;
}

struct MappingCase {
    std::string label;
    GltfMaterialFactors in;
    glm::vec3 rho, metal;
    float dielectricWeight;
    glm::vec3 tint;
    bool warns;
};

TEST(MaterialMapping, FollowsTheConventionsTable) {
    const glm::vec3 c(0.8f, 0.5f, 0.2f);
    const std::vector<MappingCase> cases = {
        {"rough dielectric", factors("t-rough-dielectric", c, 0.0f, 0.9f), c, glm::vec3(0), 0.0f, glm::vec3(0), false},
        {"rough metal: rho = c (1-t), no mirror", factors("t-rough-metal", c, 1.0f, 0.5f), c, glm::vec3(0), 0.0f,
         glm::vec3(0), false},
        {"smooth metal", factors("t-smooth-metal", c, 1.0f, 0.05f), glm::vec3(0), c, 0.0f, c, false},
        {"smooth plastic", factors("t-smooth-plastic", c, 0.0f, 0.1f), c, glm::vec3(0), 0.0f, c, false},
        {"glass t=1", factors("t-glass", c, 0.0f, 0.0f, 1.0f), glm::vec3(0), glm::vec3(0), 1.0f, c, false},
        {"smooth half metal half transmissive", factors("t-half", c, 0.5f, 0.1f, 0.5f), c * 0.25f, c * 0.5f, 0.25f,
         c, false},
        {"rough transmission warns", factors("t-rough-glass", c, 0.0f, 0.5f, 0.5f), c * 0.5f, glm::vec3(0), 0.0f,
         glm::vec3(0), true},
        {"roughness exactly 0.2 is rough", factors("t-edge", c, 1.0f, 0.2f), c, glm::vec3(0), 0.0f, glm::vec3(0),
         false},
    };
    for (const MappingCase& k : cases) {
        const int before = log::warningCount();
        const Material m = mapMaterial(k.in);
        expectNear(m.rho, k.rho, k.label + " rho");
        expectNear(m.metalReflectance, k.metal, k.label + " metalReflectance");
        EXPECT_NEAR(m.dielectricWeight, k.dielectricWeight, 1e-6f) << k.label;
        expectNear(m.transmissionTint, k.tint, k.label + " transmissionTint");
        EXPECT_EQ(log::warningCount() - before, k.warns ? 1 : 0) << k.label;
        EXPECT_EQ(m.name, k.in.name);
        EXPECT_EQ(m.baseColor, c);
    }
}

TEST(MaterialMapping, EmissionIsFactorTimesStrength) {
    GltfMaterialFactors f = factors("t-lamp", glm::vec3(0.5f), 0.0f, 1.0f);
    f.emissiveFactor = glm::vec3(1.0f, 0.5f, 0.0f);
    f.emissiveStrength = 10.0f;
    const Material m = mapMaterial(f);
    expectNear(m.emittedRadiance, glm::vec3(10.0f, 5.0f, 0.0f), "L_e");
    EXPECT_TRUE(m.emits());
    EXPECT_FALSE(mapMaterial(factors("t-dark", glm::vec3(0.5f), 0.0f, 1.0f)).emits());
}

TEST(MaterialMapping, ClampsRhoTo0999WithOneWarning) {
    const int before = log::warningCount();
    const Material m = mapMaterial(factors("t-white", glm::vec3(1.0f, 0.5f, 1.0f), 0.0f, 1.0f));
    expectNear(m.rho, glm::vec3(kMaxDiffuseReflectance, 0.5f, kMaxDiffuseReflectance), "clamped rho");
    EXPECT_EQ(log::warningCount() - before, 1);
    mapMaterial(factors("t-white", glm::vec3(1.0f), 0.0f, 1.0f));  // same material again: no second warning
    EXPECT_EQ(log::warningCount() - before, 1);
    // The glTF default material (every factor 1) is rough: rho = c = 1, clamped.
    GltfMaterialFactors defaults;
    defaults.name = "t-default";
    expectNear(mapMaterial(defaults).rho, glm::vec3(kMaxDiffuseReflectance), "default material");
}

TEST(MaterialMapping, RejectsFactorsOutsideTheSpec) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    struct Bad {
        std::string phrase;
        GltfMaterialFactors f;
    };
    std::vector<Bad> bad;
    auto add = [&](const std::string& phrase, auto edit) {
        GltfMaterialFactors f = factors("bad", glm::vec3(0.5f), 0.0f, 1.0f);
        edit(f);
        bad.push_back({phrase, f});
    };
    add("baseColorFactor[0] = 1.5 is outside [0, 1]", [](auto& f) { f.baseColorFactor.r = 1.5f; });
    add("baseColorFactor[3] = -0.1", [](auto& f) { f.baseColorFactor.a = -0.1f; });
    add("metallicFactor is not finite", [&](auto& f) { f.metallicFactor = nan; });
    add("roughnessFactor = -0.5 is outside", [](auto& f) { f.roughnessFactor = -0.5f; });
    add("roughnessFactor is not finite", [&](auto& f) { f.roughnessFactor = inf; });
    add("transmissionFactor = 1.1 is outside", [](auto& f) { f.transmission = 1.1f; });
    add("emissiveFactor[1] = 2 is outside", [](auto& f) { f.emissiveFactor.g = 2.0f; });
    add("emissiveStrength = -1 must be", [](auto& f) { f.emissiveStrength = -1.0f; });
    add("emissiveStrength = inf must be", [&](auto& f) { f.emissiveStrength = inf; });
    add("ior = 0.9 must be finite and >= 1", [](auto& f) { f.ior = 0.9f; });
    add("ior = nan must be", [&](auto& f) { f.ior = nan; });
    for (const Bad& b : bad) {
        try {
            mapMaterial(b.f);
            ADD_FAILURE() << "no error for: " << b.phrase;
        } catch (const Error& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find("material 'bad'"), std::string::npos) << message;
            EXPECT_NE(message.find(b.phrase), std::string::npos) << message << " (wanted: " << b.phrase << ")";
        }
    }
}

TEST(Fresnel, NormalIncidence) {
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.5f, 1.0f), 0.04f, 1e-6f);  // same from inside
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f, 1.0f), 0.0f, 1e-7f);   // matched media
}

TEST(Fresnel, GrazingIncidenceReflectsEverything) {
    EXPECT_NEAR(fresnelDielectric(0.0f, 1.0f, 1.5f), 1.0f, 1e-6f);
    EXPECT_GT(fresnelDielectric(1e-3f, 1.0f, 1.5f), 0.99f);
}

TEST(Fresnel, TotalInternalReflectionBeyondTheCriticalAngle) {
    const double critical = std::asin(1.0 / 1.5);
    EXPECT_EQ(fresnelDielectric(float(std::cos(critical + 0.05)), 1.5f, 1.0f), 1.0f);
    EXPECT_EQ(fresnelDielectric(0.5f, 1.5f, 1.0f), 1.0f);  // 60 degrees inside glass
    EXPECT_LT(fresnelDielectric(float(std::cos(critical - 0.05)), 1.5f, 1.0f), 1.0f);
}

TEST(Fresnel, BrewsterAngleLeavesOnlyTheSPolarisedHalf) {
    const double n = 1.5;
    const double thetaI = std::atan(n);  // Brewster: Rp = 0
    const double thetaT = std::asin(std::sin(thetaI) / n);
    const double rs = std::pow(std::sin(thetaI - thetaT) / std::sin(thetaI + thetaT), 2.0);
    EXPECT_NEAR(fresnelDielectric(float(std::cos(thetaI)), 1.0f, float(n)), rs / 2.0, 1e-6);
}

TEST(Fresnel, NegativeCosineMeansArrivingFromTheOtherSide) {
    for (float c : {0.1f, 0.5f, 0.9f}) {
        EXPECT_FLOAT_EQ(fresnelDielectric(-c, 1.0f, 1.5f), fresnelDielectric(c, 1.5f, 1.0f));
    }
    const float r = fresnelDielectric(-2.0f, 1.0f, 1.5f);  // out of range: clamped, still a reflectance
    EXPECT_GE(r, 0.0f);
    EXPECT_LE(r, 1.0f);
}

}  // namespace
}  // namespace luz
