// The scene as luz sees it after loading: world-space triangles grouped by primitive, materials
// already mapped to luz's diffuse/specular model (CONVENTIONS.md), cameras and punctual lights.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

// A material's use of a glTF texture (textureInfo): which texture, which TEXCOORD_n set, and the
// KHR_texture_transform affine map applied to those coordinates (identity when absent).
struct TextureRef {
    int texture = -1;              // index into Scene::textures; -1: none
    uint32_t texCoord = 0;         // TEXCOORD_n (KHR_texture_transform's texCoord wins when given)
    glm::mat3 uvTransform{1.0f};   // uv' = (uvTransform * vec3(uv, 1)).xy
    bool used() const { return texture >= 0; }
};

// A decoded image, sRGB-encoded 8-bit RGBA as stored in the PNG/JPEG (rows top to bottom).
struct TextureImage {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

// A glTF texture: its image and the sampler's wrap modes and magnification filter.
enum class TextureWrap { repeat, clampToEdge, mirroredRepeat };
struct Texture {
    uint32_t image = 0;  // index into Scene::images
    TextureWrap wrapS = TextureWrap::repeat, wrapT = TextureWrap::repeat;
    bool nearest = false;  // magFilter NEAREST; otherwise bilinear
};

struct Material {
    std::string name;
    // glTF factors as given (validated to lie in [0, 1] where the spec says so).
    glm::vec3 baseColor{1.0f};
    float metallic = 1.0f;
    float roughness = 1.0f;
    float transmission = 0.0f;
    float ior = 1.5f;
    bool doubleSided = false;
    // Emitted radiance L_e = emissiveFactor * emissive_strength (W / (m^2 sr) or scene units).
    glm::vec3 emittedRadiance{0.0f};
    // Diffuse reflectance seen by the radiosity solve, clamped to <= 0.999 per channel.
    glm::vec3 rho{0.0f};
    // Ideal specular terms for the ray pass: metals reflect metalReflectance at every angle;
    // dielectrics reflect/transmit by Fresnel weighted by dielectricWeight (see materials.h).
    glm::vec3 metalReflectance{0.0f};
    float dielectricWeight = 0.0f;  // (1 - m) t for smooth surfaces, else 0
    glm::vec3 transmissionTint{0.0f};
    // baseColorTexture scales rho (the diffuse term) texel by texel; emissiveTexture scales
    // emittedRadiance. The texels are sRGB-encoded; both are linearised before use.
    TextureRef baseColorTexture, emissiveTexture;

    bool textured() const { return baseColorTexture.used() || emissiveTexture.used(); }
    bool emits() const { return emittedRadiance != glm::vec3(0.0f); }
    bool specular() const { return metalReflectance != glm::vec3(0.0f) || dielectricWeight > 0.0f; }
};

// One glTF primitive instance after its node transform: a triangle list in world space.
struct TriangleMesh {
    std::string name;              // mesh name, for messages
    uint32_t material = 0;         // index into Scene::materials
    std::vector<glm::vec3> positions;  // world space, metres
    std::vector<uint32_t> indices;     // 3 per triangle, counter-clockwise front faces
    // TEXCOORD_n per vertex, for the sets its material's textures use (others stay empty).
    std::vector<std::vector<glm::vec2>> texcoords;
    // NORMAL per vertex (glTF 2.0 3.7.2.1), world space: the node's normal matrix (inverse
    // transpose) applied, renormalised; (0, 0, 0) where the file's normal is zero or not finite (its
    // triangles are shaded flat). Empty: the primitive has no NORMAL, flat normals (the spec's rule).
    std::vector<glm::vec3> normals;
};

struct Camera {
    std::string name;
    glm::vec3 position{0.0f};
    glm::vec3 forward{0.0f, 0.0f, -1.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float yfov = 0.785398f;     // radians
    float aspectRatio = 0.0f;   // 0: take the image's
    float znear = 0.01f;
    float zfar = 0.0f;          // 0: infinite
};

enum class LightType { point, spot, directional };

// KHR_lights_punctual, kept for the ray pass (CONVENTIONS.md: color * intensity is radiant
// intensity I per steradian, or irradiance for directional lights).
struct PunctualLight {
    std::string name;
    LightType type = LightType::point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};
    glm::vec3 intensity{1.0f};
    float range = 0.0f;  // 0: infinite
    float innerConeAngle = 0.0f;
    float outerConeAngle = 0.785398f;
};

struct Bounds {
    glm::vec3 min{1e30f};
    glm::vec3 max{-1e30f};
    void extend(const glm::vec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
    bool empty() const { return min.x > max.x; }
    glm::vec3 centre() const { return 0.5f * (min + max); }
    float diagonal() const { return empty() ? 0.0f : glm::length(max - min); }
};

struct Scene {
    std::filesystem::path source;
    std::vector<Material> materials;
    std::vector<TriangleMesh> meshes;
    std::vector<Camera> cameras;
    std::vector<PunctualLight> lights;
    std::vector<TextureImage> images;  // only those a material's base colour or emissive texture uses
    std::vector<Texture> textures;
    // Of the positions above, so in the same working frame; bounds + worldOrigin in the file's.
    Bounds bounds;
    uint32_t sceneIndex = 0;  // which of the file's scenes this is
    uint32_t sceneCount = 0;  // how many the file has
    // Where the scene's coordinate origin lies in the glTF's world: every position above is
    // relative to it (float32 precision far from the origin; see gltf_loader.cpp). 0 for scenes
    // near the glTF origin; only a far scene is shifted, by a multiple of a power of two.
    glm::dvec3 worldOrigin{0.0};

    size_t triangleCount() const {
        size_t n = 0;
        for (const auto& m : meshes) n += m.indices.size() / 3;
        return n;
    }
};

}  // namespace luz
