// glTF 2.0 (.gltf / .glb) to luz's Scene, treating the file as hostile: the GLB header and the JSON
// are checked before tinygltf sees them, every URI goes through folder-confined file access, every
// range is checked before it is read, images are checked PNG/JPEG with capped dimensions.
#include "scene/gltf_loader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "scene/gltf_accessors.h"
#include "scene/gltf_prescan.h"
#include "scene/image_decode.h"
#include "scene/materials.h"
#include "scene/safe_files.h"

namespace luz {
namespace {

// glTF NORMALs to world space: the inverse transpose of the node's linear part keeps them
// perpendicular to the transformed surface and on its outer side, mirroring (negative determinant)
// transforms included, whose triangles the loader turns back to counter-clockwise. Renormalised;
// a zero or non-finite result (a bad file normal, a singular transform) becomes (0, 0, 0).
std::vector<glm::vec3> worldNormals(const std::vector<glm::vec3>& local, const glm::dmat4& world) {
    const glm::dmat3 linear(world);
    const bool singular = glm::determinant(linear) == 0.0;
    const glm::dmat3 normalMatrix = singular ? glm::dmat3(0.0) : glm::transpose(glm::inverse(linear));
    std::vector<glm::vec3> out(local.size(), glm::vec3(0.0f));
    for (size_t i = 0; i < local.size(); ++i) {
        const glm::dvec3 n = normalMatrix * glm::dvec3(local[i]);
        const double length = glm::length(n);
        if (std::isfinite(length) && length > 1e-30) out[i] = glm::vec3(n / length);
    }
    return out;
}

namespace fs = std::filesystem;
using ull = unsigned long long;
using nlohmann::json;

std::string oneLine(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '\n' || c == '\r') {
            if (!out.empty() && out.back() != ' ') out += "; ";
        } else {
            out += c;
        }
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
    return out;
}

// What the tinygltf callbacks share.
struct LoadContext {
    const ConfinedFolder* folder = nullptr;
    std::map<int, std::vector<uint8_t>> dataUriImages;  // encoded bytes of data: URI images
};

// Never reads bufferView image bytes (they are range-checked and decoded after loading); keeps a
// copy of data: URI images, which tinygltf has decoded into its own vector.
bool deferImage(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                const unsigned char* bytes, int size, void* user) {
    if (image->bufferView >= 0) return true;
    auto* context = static_cast<LoadContext*>(user);
    if (bytes && size > 0) context->dataUriImages[index].assign(bytes, bytes + size);
    return true;
}

std::string expandFilePath(const std::string& path, void*) { return path; }  // never wordexp

bool fileExists(const std::string& path, void* user) {
    return static_cast<LoadContext*>(user)->folder->locate(path, nullptr).has_value();
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    try {
        *out = static_cast<LoadContext*>(user)->folder->read(path);
        return true;
    } catch (const std::exception& e) {
        if (err) *err = e.what();
        return false;
    }
}

// Turns a loaded tinygltf model into luz's Scene.
class SceneBuilder {
public:
    SceneBuilder(const tinygltf::Model& model, const fs::path& file, const LoadLimits& limits,
                 const ConfinedFolder& folder, const LoadContext& context, int sceneIndex)
        : model_(model), file_(file), limits_(limits), folder_(folder), context_(context), sceneIndex_(sceneIndex) {}

    Scene build();

private:
    void warnKind(const std::string& message) {
        if (warned_.insert(message).second) log::warn(file_.string() + ": " + message);
    }
    void checkImages();
    TextureRef textureRef(const tinygltf::TextureInfo& info, const std::string& material, const char* slot);
    void mapMaterials();
    uint32_t materialIndex(int gltfMaterial, int mesh, size_t primitive);
    void checkNodeGraph();
    glm::dmat4 localMatrix(int index) const;
    void addNode(int index, const glm::dmat4& world);
    void extendBounds(int root, glm::dvec3& lo, glm::dvec3& hi) const;
    void addPrimitive(int meshIndex, size_t p, const glm::dmat4& world);
    void addCamera(int cameraIndex, int nodeIndex, const glm::dmat4& world);
    void addLight(const tinygltf::Node& node, int nodeIndex, const glm::dmat4& world);

    const tinygltf::Model& model_;
    const fs::path& file_;
    const LoadLimits& limits_;
    const ConfinedFolder& folder_;
    const LoadContext& context_;
    const int sceneIndex_;
    Scene scene_;
    std::array<size_t, 4> skipped_{};  // points, lines, line loops, line strips (glTF modes 0-3)
    std::vector<int> parent_;
    int defaultMaterial_ = -1;
    std::set<std::string> warned_;
};

void SceneBuilder::checkImages() {
    // Images some material's base colour or emissive texture shows are kept; the rest are still
    // checked and decoded (a corrupt file is an error either way), then dropped.
    std::set<int> used;
    auto use = [&](const tinygltf::TextureInfo& info) {
        if (info.index >= 0 && size_t(info.index) < model_.textures.size()) used.insert(model_.textures[size_t(info.index)].source);
    };
    for (const tinygltf::Material& m : model_.materials) {
        use(m.pbrMetallicRoughness.baseColorTexture);
        use(m.emissiveTexture);
    }
    scene_.images.resize(model_.images.size());
    for (size_t i = 0; i < model_.images.size(); ++i) {
        const tinygltf::Image& image = model_.images[i];
        try {
            std::vector<unsigned char> owned;
            std::span<const uint8_t> bytes;
            if (image.bufferView >= 0) {
                checkBufferView(model_, image.bufferView);
                const tinygltf::BufferView& view = model_.bufferViews[size_t(image.bufferView)];
                bytes = std::span(model_.buffers[size_t(view.buffer)].data).subspan(view.byteOffset, view.byteLength);
            } else if (auto it = context_.dataUriImages.find(int(i)); it != context_.dataUriImages.end()) {
                bytes = it->second;
            } else if (!image.uri.empty()) {
                std::string why;
                const auto path = folder_.locateUri(percentDecode(image.uri), &why);
                if (!path) throw Error(strf("uri '%s' %s", image.uri.c_str(), why.c_str()));
                owned = readFileCapped(*path, limits_.maxFileBytes);
                bytes = owned;
                // A file of its own: name it, so the user knows which one is broken.
                try {
                    DecodedImage decoded = decodeImage(bytes, limits_);
                    if (used.contains(int(i))) scene_.images[i] = {decoded.width, decoded.height, std::move(decoded.rgba)};
                } catch (const Error& e) {
                    throw Error(strf("file '%s': %s", image.uri.c_str(), e.what()));
                }
                continue;
            } else {
                throw Error("has no data");
            }
            DecodedImage decoded = decodeImage(bytes, limits_);
            if (used.contains(int(i))) scene_.images[i] = {decoded.width, decoded.height, std::move(decoded.rgba)};
        } catch (const Error& e) {
            throw Error(strf("image %zu: %s", i, e.what()));
        }
    }
    auto wrap = [](int mode, size_t sampler) {
        switch (mode) {
            case TINYGLTF_TEXTURE_WRAP_REPEAT: return TextureWrap::repeat;
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::clampToEdge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::mirroredRepeat;
            default: throw Error(strf("sampler %zu: unknown wrap mode %d", sampler, mode));
        }
    };
    for (size_t i = 0; i < model_.textures.size(); ++i) {
        const tinygltf::Texture& texture = model_.textures[i];
        if (texture.source < -1 || texture.source >= int(model_.images.size()))
            throw Error(strf("texture %zu: image %d does not exist", i, texture.source));
        if (texture.sampler < -1 || texture.sampler >= int(model_.samplers.size()))
            throw Error(strf("texture %zu: sampler %d does not exist", i, texture.sampler));
        Texture out;
        out.image = texture.source < 0 ? UINT32_MAX : uint32_t(texture.source);
        if (texture.sampler >= 0) {
            const tinygltf::Sampler& sampler = model_.samplers[size_t(texture.sampler)];
            out.wrapS = wrap(sampler.wrapS, size_t(texture.sampler));
            out.wrapT = wrap(sampler.wrapT, size_t(texture.sampler));
            out.nearest = sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
        }
        scene_.textures.push_back(out);
    }
}

// A textureInfo as luz uses it: the texture, its TEXCOORD set and the KHR_texture_transform map
// uv' = T R S uv. The rotation turns the UVs counter-clockwise (in the image, whose v runs down) by
// `rotation`: u' = cos u + sin v, v' = -sin u + cos v, the form under which the extension's example
// (offset [0, 1], rotation pi/2, scale 0.5) picks the image's lower left quadrant.
TextureRef SceneBuilder::textureRef(const tinygltf::TextureInfo& info, const std::string& material, const char* slot) {
    TextureRef ref;
    if (info.index < 0) return ref;
    if (size_t(info.index) >= scene_.textures.size())
        throw Error(strf("material '%s': %s %d does not exist", material.c_str(), slot, info.index));
    const Texture& texture = scene_.textures[size_t(info.index)];
    if (texture.image == UINT32_MAX || scene_.images[texture.image].rgba.empty()) {
        warnKind(strf("material '%s': %s has no PNG/JPEG image luz can use; it is left out", material.c_str(), slot));
        return ref;
    }
    if (info.texCoord < 0 || info.texCoord > 7)
        throw Error(strf("material '%s': %s texCoord %d is not in [0, 7]", material.c_str(), slot, info.texCoord));
    ref.texture = info.index;
    ref.texCoord = uint32_t(info.texCoord);
    auto ext = info.extensions.find("KHR_texture_transform");
    if (ext == info.extensions.end() || !ext->second.IsObject()) return ref;
    const tinygltf::Value& t = ext->second;
    auto numbers = [&](const char* key, std::vector<double> fallback) {
        if (!t.Has(key)) return fallback;
        const tinygltf::Value& v = t.Get(key);
        std::vector<double> out;
        if (v.IsNumber()) out.push_back(v.GetNumberAsDouble());
        else if (v.IsArray())
            for (size_t k = 0; k < v.ArrayLen(); ++k)
                out.push_back(v.Get(int(k)).IsNumber() ? v.Get(int(k)).GetNumberAsDouble() : std::nan(""));
        if (out.size() != fallback.size() || !std::all_of(out.begin(), out.end(), [](double x) { return std::isfinite(x); }))
            throw Error(strf("material '%s': %s KHR_texture_transform.%s must be %zu finite number(s)", material.c_str(),
                             slot, key, fallback.size()));
        return out;
    };
    const auto offset = numbers("offset", {0.0, 0.0});
    const double rotation = numbers("rotation", {0.0})[0];
    const auto scale = numbers("scale", {1.0, 1.0});
    if (t.Has("texCoord")) {
        const int set = t.Get("texCoord").IsInt() ? t.Get("texCoord").GetNumberAsInt() : -1;
        if (set < 0 || set > 7)
            throw Error(strf("material '%s': %s KHR_texture_transform.texCoord is not an integer in [0, 7]",
                             material.c_str(), slot));
        ref.texCoord = uint32_t(set);
    }
    const float c = float(std::cos(rotation)), sn = float(std::sin(rotation));
    const glm::mat3 T(1, 0, 0, 0, 1, 0, float(offset[0]), float(offset[1]), 1);
    const glm::mat3 R(c, -sn, 0, sn, c, 0, 0, 0, 1);  // columns: (cos, -sin), (sin, cos)
    const glm::mat3 S(float(scale[0]), 0, 0, 0, float(scale[1]), 0, 0, 0, 1);
    ref.uvTransform = T * R * S;
    return ref;
}

float extensionNumber(const tinygltf::ExtensionMap& extensions, const std::string& material, const char* extension,
                      const char* key, float fallback) {
    auto it = extensions.find(extension);
    if (it == extensions.end() || !it->second.IsObject() || !it->second.Has(key)) return fallback;
    const tinygltf::Value& value = it->second.Get(key);
    if (!value.IsNumber()) throw Error(strf("material '%s': %s.%s is not a number", material.c_str(), extension, key));
    return float(value.GetNumberAsDouble());
}

void SceneBuilder::mapMaterials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) {
        const tinygltf::Material& m = model_.materials[i];
        GltfMaterialFactors f;
        f.name = m.name.empty() ? strf("#%zu", i) : m.name;
        const auto& bc = m.pbrMetallicRoughness.baseColorFactor;
        if (bc.size() != 4) throw Error(strf("material '%s': baseColorFactor must have 4 numbers", f.name.c_str()));
        f.baseColorFactor = glm::vec4(float(bc[0]), float(bc[1]), float(bc[2]), float(bc[3]));
        f.metallicFactor = float(m.pbrMetallicRoughness.metallicFactor);
        f.roughnessFactor = float(m.pbrMetallicRoughness.roughnessFactor);
        if (m.emissiveFactor.size() == 3)
            f.emissiveFactor = glm::vec3(float(m.emissiveFactor[0]), float(m.emissiveFactor[1]), float(m.emissiveFactor[2]));
        else if (!m.emissiveFactor.empty())
            throw Error(strf("material '%s': emissiveFactor must have 3 numbers", f.name.c_str()));
        f.emissiveStrength = extensionNumber(m.extensions, f.name, "KHR_materials_emissive_strength", "emissiveStrength", 1.0f);
        f.transmission = extensionNumber(m.extensions, f.name, "KHR_materials_transmission", "transmissionFactor", 0.0f);
        f.ior = extensionNumber(m.extensions, f.name, "KHR_materials_ior", "ior", 1.5f);
        f.doubleSided = m.doubleSided;
        Material mapped = mapMaterial(f);
        mapped.baseColorTexture = textureRef(m.pbrMetallicRoughness.baseColorTexture, f.name, "baseColorTexture");
        mapped.emissiveTexture = textureRef(m.emissiveTexture, f.name, "emissiveTexture");
        scene_.materials.push_back(std::move(mapped));
    }
}

uint32_t SceneBuilder::materialIndex(int gltfMaterial, int mesh, size_t primitive) {
    if (gltfMaterial >= 0) {
        if (size_t(gltfMaterial) >= model_.materials.size())
            throw Error(strf("mesh %d primitive %zu: material %d does not exist", mesh, primitive, gltfMaterial));
        return uint32_t(gltfMaterial);
    }
    if (defaultMaterial_ < 0) {  // glTF's default material: every factor at its default
        GltfMaterialFactors f;
        f.name = "glTF default";
        defaultMaterial_ = int(scene_.materials.size());
        scene_.materials.push_back(mapMaterial(f));
    }
    return uint32_t(defaultMaterial_);
}

void SceneBuilder::checkNodeGraph() {
    const int n = int(model_.nodes.size());
    parent_.assign(size_t(n), -1);
    for (int i = 0; i < n; ++i) {
        for (int child : model_.nodes[size_t(i)].children) {
            if (child < 0 || child >= n) throw Error(strf("node %d: child %d does not exist", i, child));
            if (child == i) throw Error(strf("node %d is its own child", i));
            if (parent_[size_t(child)] != -1)
                throw Error(strf("node %d has two parents (nodes %d and %d)", child, parent_[size_t(child)], i));
            parent_[size_t(child)] = i;
        }
    }
    std::vector<char> state(size_t(n), 0);  // 0 unseen, 1 on the current chain, 2 reaches a root
    for (int i = 0; i < n; ++i) {
        std::vector<int> chain;
        int j = i;
        while (j != -1 && state[size_t(j)] == 0) {
            state[size_t(j)] = 1;
            chain.push_back(j);
            j = parent_[size_t(j)];
        }
        if (j != -1 && state[size_t(j)] == 1) throw Error(strf("node cycle: node %d is its own ancestor", j));
        for (int c : chain) state[size_t(c)] = 2;
    }
}

glm::dmat4 SceneBuilder::localMatrix(int index) const {
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    auto finite = [&](const std::vector<double>& v, const char* what) {
        for (double x : v)
            if (!std::isfinite(x)) throw Error(strf("node %d: %s is not finite", index, what));
    };
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) throw Error(strf("node %d: matrix must have 16 numbers", index));
        finite(node.matrix, "matrix");
        return glm::make_mat4(node.matrix.data());  // glTF and glm are both column-major
    }
    glm::dmat4 m(1.0);
    if (!node.translation.empty()) {
        if (node.translation.size() != 3) throw Error(strf("node %d: translation must have 3 numbers", index));
        finite(node.translation, "translation");
        m = glm::translate(m, glm::make_vec3(node.translation.data()));
    }
    if (!node.rotation.empty()) {
        if (node.rotation.size() != 4) throw Error(strf("node %d: rotation must have 4 numbers", index));
        finite(node.rotation, "rotation");
        glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        const double length = glm::length(q);
        if (length < 1e-12) throw Error(strf("node %d: rotation quaternion is zero", index));
        m = m * glm::mat4_cast(q / length);
    }
    if (!node.scale.empty()) {
        if (node.scale.size() != 3) throw Error(strf("node %d: scale must have 3 numbers", index));
        finite(node.scale, "scale");
        m = glm::scale(m, glm::make_vec3(node.scale.data()));
    }
    return m;
}

void SceneBuilder::addPrimitive(int meshIndex, size_t p, const glm::dmat4& world) {
    const tinygltf::Mesh& mesh = model_.meshes[size_t(meshIndex)];
    const tinygltf::Primitive& prim = mesh.primitives[p];
    if (prim.mode >= 0 && prim.mode <= 3) {
        ++skipped_[size_t(prim.mode)];  // one warning for all of them, once the scene is built
        return;
    }
    if (prim.mode < 0 || prim.mode > 6) throw Error(strf("mesh %d primitive %zu: unknown mode %d", meshIndex, p, prim.mode));
    if (!prim.targets.empty())
        warnKind("morph targets are not applied: meshes render in their bind pose (the base positions)");
    const std::string where = strf("mesh %d primitive %zu", meshIndex, p);
    auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) throw Error(where + ": no POSITION attribute");
    const std::vector<glm::vec3> local = readPositions(model_, position->second, "POSITION of " + where);
    std::vector<uint32_t> vertices;
    if (prim.indices >= 0) {
        vertices = readIndices(model_, prim.indices, local.size(), "indices of " + where);
    } else {
        vertices.resize(local.size());
        for (size_t i = 0; i < vertices.size(); ++i) vertices[i] = uint32_t(i);
    }

    TriangleMesh out;
    out.name = mesh.name.empty() ? strf("mesh %d", meshIndex) : mesh.name;
    out.material = materialIndex(prim.material, meshIndex, p);
    const size_t n = vertices.size();
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        if (n % 3 != 0) throw Error(strf("%s: %zu vertices is not a multiple of 3 for a triangle list", where.c_str(), n));
        out.indices = std::move(vertices);
    } else {
        // Strips and fans as the glTF spec numbers them, skipping the degenerate joins.
        for (size_t i = 0; i + 2 < n; ++i) {
            uint32_t a, b, c;
            if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                a = vertices[i];
                b = vertices[i + 1 + i % 2];
                c = vertices[i + 2 - i % 2];
            } else {
                a = vertices[i + 1];
                b = vertices[i + 2];
                c = vertices[0];
            }
            if (a == b || b == c || a == c) continue;
            out.indices.insert(out.indices.end(), {a, b, c});
        }
    }
    if (glm::determinant(glm::dmat3(world)) < 0.0)  // a mirroring transform: keep fronts counter-clockwise
        for (size_t t = 0; t + 2 < out.indices.size(); t += 3) std::swap(out.indices[t + 1], out.indices[t + 2]);

    Material& material = scene_.materials[out.material];
    for (TextureRef* ref : {&material.baseColorTexture, &material.emissiveTexture}) {
        if (!ref->used()) continue;
        const std::string name = strf("TEXCOORD_%u", ref->texCoord);
        auto attribute = prim.attributes.find(name);
        if (attribute == prim.attributes.end()) {
            // One primitive without the set would leave the texture unmapped there: luz keeps one
            // mapping per material, so the texture is left out (factors only) for all its uses.
            warnKind(strf("material '%s': %s has no %s; the texture is left out", material.name.c_str(), where.c_str(),
                          name.c_str()));
            *ref = TextureRef{};
            continue;
        }
        if (out.texcoords.size() <= ref->texCoord) out.texcoords.resize(ref->texCoord + 1);
        if (!out.texcoords[ref->texCoord].empty()) continue;
        out.texcoords[ref->texCoord] = readTexcoords(model_, attribute->second, name + " of " + where);
        if (out.texcoords[ref->texCoord].size() != local.size())
            throw Error(strf("%s: %s has %zu elements, POSITION %zu", where.c_str(), name.c_str(),
                             out.texcoords[ref->texCoord].size(), local.size()));
    }

    auto normal = prim.attributes.find("NORMAL");
    if (normal != prim.attributes.end() && !out.indices.empty()) {
        out.normals = worldNormals(readNormals(model_, normal->second, "NORMAL of " + where), world);
        if (out.normals.size() != local.size())
            throw Error(strf("%s: NORMAL has %zu elements, POSITION %zu", where.c_str(), out.normals.size(), local.size()));
        size_t unusable = 0;
        for (const glm::vec3& n : out.normals) unusable += n == glm::vec3(0.0f) ? 1 : 0;
        if (unusable != 0)
            log::warn(strf("%s: %s: %zu of %zu NORMALs are zero or not finite; their triangles are shaded flat",
                           file_.string().c_str(), where.c_str(), unusable, out.normals.size()));
    }

    out.positions.reserve(local.size());
    for (const glm::vec3& v : local) {
        const glm::vec3 w = glm::vec3(world * glm::dvec4(glm::dvec3(v), 1.0));
        if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z))
            throw Error(where + ": a world-space position is not finite (node transform too large)");
        out.positions.push_back(w);
        scene_.bounds.extend(w);
    }
    if (!out.indices.empty()) scene_.meshes.push_back(std::move(out));
}

void SceneBuilder::addCamera(int cameraIndex, int nodeIndex, const glm::dmat4& world) {
    if (cameraIndex < 0 || size_t(cameraIndex) >= model_.cameras.size())
        throw Error(strf("node %d: camera %d does not exist", nodeIndex, cameraIndex));
    const tinygltf::Camera& camera = model_.cameras[size_t(cameraIndex)];
    if (camera.type == "orthographic") {
        warnKind("orthographic cameras are skipped (luz has perspective cameras only)");
        return;
    }
    if (camera.type != "perspective") throw Error(strf("camera %d: unknown type '%s'", cameraIndex, camera.type.c_str()));
    const tinygltf::PerspectiveCamera& p = camera.perspective;
    if (!std::isfinite(p.yfov) || p.yfov <= 0.0 || p.yfov >= std::numbers::pi)
        throw Error(strf("camera %d: yfov %g is not in (0, pi)", cameraIndex, p.yfov));
    if (!std::isfinite(p.znear) || p.znear <= 0.0) throw Error(strf("camera %d: znear %g is not > 0", cameraIndex, p.znear));
    if (!std::isfinite(p.zfar) || (p.zfar != 0.0 && p.zfar <= p.znear))
        throw Error(strf("camera %d: zfar %g is not beyond znear %g", cameraIndex, p.zfar, p.znear));
    if (!std::isfinite(p.aspectRatio) || p.aspectRatio < 0.0)
        throw Error(strf("camera %d: aspectRatio %g is not > 0", cameraIndex, p.aspectRatio));
    const glm::dmat3 basis(world);
    const glm::dvec3 forward = basis * glm::dvec3(0, 0, -1);
    glm::dvec3 up = basis * glm::dvec3(0, 1, 0);
    up -= glm::dot(up, forward) / glm::dot(forward, forward) * forward;
    if (!(glm::length(forward) > 1e-12) || !(glm::length(up) > 1e-12))
        throw Error(strf("node %d: camera %d has a singular transform", nodeIndex, cameraIndex));
    Camera c;
    c.name = !camera.name.empty() ? camera.name : !model_.nodes[size_t(nodeIndex)].name.empty()
                                                      ? model_.nodes[size_t(nodeIndex)].name
                                                      : strf("camera %d", cameraIndex);
    c.position = glm::vec3(world[3]);
    c.forward = glm::vec3(glm::normalize(forward));
    c.up = glm::vec3(glm::normalize(up));
    c.yfov = float(p.yfov);
    c.aspectRatio = float(p.aspectRatio);
    c.znear = float(p.znear);
    c.zfar = float(p.zfar);
    scene_.cameras.push_back(c);
}

void SceneBuilder::addLight(const tinygltf::Node& node, int nodeIndex, const glm::dmat4& world) {
    auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext == node.extensions.end()) return;
    if (!ext->second.IsObject() || !ext->second.Has("light") || !ext->second.Get("light").IsInt())
        throw Error(strf("node %d: KHR_lights_punctual has no integer \"light\"", nodeIndex));
    const int index = ext->second.Get("light").GetNumberAsInt();
    if (index < 0 || size_t(index) >= model_.lights.size())
        throw Error(strf("node %d: light %d does not exist", nodeIndex, index));
    const tinygltf::Light& light = model_.lights[size_t(index)];
    PunctualLight out;
    out.name = light.name.empty() ? strf("light %d", index) : light.name;
    if (light.type == "point") out.type = LightType::point;
    else if (light.type == "spot") out.type = LightType::spot;
    else if (light.type == "directional") out.type = LightType::directional;
    else throw Error(strf("light %d: unknown type '%s'", index, light.type.c_str()));
    glm::dvec3 color(1.0);
    if (!light.color.empty()) {
        if (light.color.size() != 3) throw Error(strf("light %d: color must have 3 numbers", index));
        color = glm::make_vec3(light.color.data());
    }
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(color[i]) || color[i] < 0.0)
            throw Error(strf("light %d: color[%d] = %g is not finite and >= 0", index, i, color[i]));
    if (!std::isfinite(light.intensity) || light.intensity < 0.0)
        throw Error(strf("light %d: intensity %g is not finite and >= 0", index, light.intensity));
    if (!std::isfinite(light.range) || light.range < 0.0)
        throw Error(strf("light %d: range %g is not finite and > 0", index, light.range));
    const double inner = light.spot.innerConeAngle, outer = light.spot.outerConeAngle;
    if (out.type == LightType::spot &&
        !(std::isfinite(inner) && std::isfinite(outer) && inner >= 0.0 && inner < outer && outer <= std::numbers::pi / 2 + 1e-9))
        throw Error(strf("light %d: spot cone angles %g, %g are not 0 <= inner < outer <= pi/2", index, inner, outer));
    const glm::dvec3 direction = glm::dmat3(world) * glm::dvec3(0, 0, -1);
    if (!(glm::length(direction) > 1e-12)) throw Error(strf("node %d: light %d has a singular transform", nodeIndex, index));
    out.position = glm::vec3(world[3]);
    out.direction = glm::vec3(glm::normalize(direction));
    out.intensity = glm::vec3(color * light.intensity);
    out.range = float(light.range);
    out.innerConeAngle = float(inner);
    out.outerConeAngle = float(outer);
    scene_.lights.push_back(out);
}

void SceneBuilder::addNode(int root, const glm::dmat4& rootParent) {
    std::vector<std::pair<int, glm::dmat4>> stack{{root, rootParent}};
    while (!stack.empty()) {
        auto [index, parentWorld] = stack.back();
        stack.pop_back();
        const tinygltf::Node& node = model_.nodes[size_t(index)];
        const glm::dmat4 world = parentWorld * localMatrix(index);
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= model_.meshes.size())
                throw Error(strf("node %d: mesh %d does not exist", index, node.mesh));
            // A skinned mesh ignores its node's transform (glTF 2.0 3.7.3.3); in the bind pose every
            // joint matrix times its inverse bind matrix is the identity, so the stored positions
            // are already where the bind pose puts them.
            glm::dmat4 meshWorld = world;
            if (node.skin >= 0) {
                if (size_t(node.skin) >= model_.skins.size())
                    throw Error(strf("node %d: skin %d does not exist", index, node.skin));
                warnKind("skins are not animated: skinned meshes render in their bind pose");
                meshWorld = glm::dmat4(1.0);
            }
            if (glm::determinant(glm::dmat3(meshWorld)) == 0.0)
                warnKind(strf("node %d has a singular transform; its mesh is flat", index));
            for (size_t p = 0; p < model_.meshes[size_t(node.mesh)].primitives.size(); ++p)
                addPrimitive(node.mesh, p, meshWorld);
        }
        if (node.camera >= 0) addCamera(node.camera, index, world);
        addLight(node, index, world);
        for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back({*it, world});
    }
}

// World-space bounds of the triangle primitives under root, in double, so the working origin is
// known before any vertex is converted to float32: from the POSITION accessor's min/max (glTF
// requires them), else from the positions themselves. (Counting such a primitive as its node's
// origin made a small triangle 5 m out look like a point there, and the whole scene was moved.)
// A primitive whose positions cannot be read adds nothing: addPrimitive reports it.
void SceneBuilder::extendBounds(int root, glm::dvec3& lo, glm::dvec3& hi) const {
    std::vector<std::pair<int, glm::dmat4>> stack{{root, glm::dmat4(1.0)}};
    while (!stack.empty()) {
        auto [index, parentWorld] = stack.back();
        stack.pop_back();
        const tinygltf::Node& node = model_.nodes[size_t(index)];
        const glm::dmat4 world = parentWorld * localMatrix(index);
        auto extend = [&](const glm::dvec3& p) {
            const glm::dvec3 w = glm::dvec3(world * glm::dvec4(p, 1.0));
            if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) return;
            lo = glm::min(lo, w);
            hi = glm::max(hi, w);
        };
        if (node.mesh >= 0 && size_t(node.mesh) < model_.meshes.size())
            for (const tinygltf::Primitive& prim : model_.meshes[size_t(node.mesh)].primitives) {
                if (prim.mode < 4 || prim.mode > 6) continue;  // points and lines are skipped
                auto position = prim.attributes.find("POSITION");
                const tinygltf::Accessor* a = position != prim.attributes.end() && position->second >= 0 &&
                                                      size_t(position->second) < model_.accessors.size()
                                                  ? &model_.accessors[size_t(position->second)]
                                                  : nullptr;
                if (a && a->minValues.size() == 3 && a->maxValues.size() == 3) {
                    for (int corner = 0; corner < 8; ++corner)
                        extend({(corner & 1 ? a->maxValues : a->minValues)[0], (corner & 2 ? a->maxValues : a->minValues)[1],
                                (corner & 4 ? a->maxValues : a->minValues)[2]});
                } else if (a) {
                    try {
                        for (const glm::vec3& p : readPositions(model_, position->second, "POSITION")) extend(glm::dvec3(p));
                    } catch (const std::exception&) {
                    }
                }
            }
        for (int child : node.children)
            if (child >= 0 && size_t(child) < model_.nodes.size()) stack.push_back({child, world});
    }
}

// luz works relative to a point near the scene's centre: float32 positions 1e4 m from the origin
// have ~1 mm resolution (a 3 cm Cornell-box patch then moved by up to 3 %, and the render of the
// box moved there differed from the original by 48 % mean relative error). The node transforms
// are composed in double with this shift in front, so only coordinates relative to it reach
// float32. The centre is rounded to a power of two at least 16 times the scene's size: scenes near
// the origin keep their coordinates exactly, far ones come back to within ~8 sizes of it.
glm::dvec3 workingOrigin(const glm::dvec3& lo, const glm::dvec3& hi) {
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return glm::dvec3(0.0);
    const double size = std::max(glm::length(hi - lo), 1e-30);
    const double quantum = std::exp2(std::ceil(std::log2(16.0 * size)));
    const glm::dvec3 origin = glm::round(0.5 * (lo + hi) / quantum) * quantum;
    return std::isfinite(origin.x) && std::isfinite(origin.y) && std::isfinite(origin.z) ? origin : glm::dvec3(0.0);
}

Scene SceneBuilder::build() {
    scene_.source = file_;
    for (const std::string& name : model_.extensionsUsed)
        if (!isSupportedGltfExtension(name)) warnKind(strf("extension '%s' is not supported and is ignored", name.c_str()));
    for (size_t i = 0; i < model_.bufferViews.size(); ++i) checkBufferView(model_, int(i));
    checkImages();
    mapMaterials();
    checkNodeGraph();

    scene_.sceneCount = uint32_t(model_.scenes.size());
    if (model_.scenes.empty()) {
        if (!model_.nodes.empty()) throw Error("no scene (the file has nodes but no scenes)");
        if (sceneIndex_ >= 0) throw UsageError(strf("--scene %d: the file has no scenes", sceneIndex_));
    } else {
        if (sceneIndex_ >= 0 && size_t(sceneIndex_) >= model_.scenes.size())
            throw UsageError(strf("--scene %d: the file has %zu scene%s (0..%zu)", sceneIndex_, model_.scenes.size(),
                                  model_.scenes.size() == 1 ? "" : "s", model_.scenes.size() - 1));
        const int sceneIndex = sceneIndex_ >= 0 ? sceneIndex_ : model_.defaultScene < 0 ? 0 : model_.defaultScene;
        if (size_t(sceneIndex) >= model_.scenes.size())
            throw Error(strf("default scene %d does not exist (the file has %zu)", sceneIndex, model_.scenes.size()));
        scene_.sceneIndex = uint32_t(sceneIndex);
        std::set<int> roots;
        for (int root : model_.scenes[size_t(sceneIndex)].nodes) {
            if (root < 0 || size_t(root) >= model_.nodes.size())
                throw Error(strf("scene %d: node %d does not exist", sceneIndex, root));
            if (parent_[size_t(root)] != -1)
                throw Error(strf("scene %d: root node %d is also a child of node %d", sceneIndex, root, parent_[size_t(root)]));
            if (!roots.insert(root).second) throw Error(strf("scene %d lists node %d twice", sceneIndex, root));
        }
        glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
        for (int root : model_.scenes[size_t(sceneIndex)].nodes) extendBounds(root, lo, hi);
        scene_.worldOrigin = workingOrigin(lo, hi);
        const glm::dmat4 shift = glm::translate(glm::dmat4(1.0), -scene_.worldOrigin);
        for (int root : model_.scenes[size_t(sceneIndex)].nodes) addNode(root, shift);
    }
    const size_t skipped = skipped_[0] + skipped_[1] + skipped_[2] + skipped_[3];
    if (scene_.triangleCount() == 0)
        throw Error(skipped > 0 ? strf("nothing to draw: scene %u has no triangles (%zu point/line primitive%s skipped)",
                                       scene_.sceneIndex, skipped, skipped == 1 ? "" : "s")
                                : strf("nothing to draw: scene %u has no triangles", scene_.sceneIndex));
    if (skipped > 0) {
        static const char* kNames[] = {"points", "lines", "line loops", "line strips"};
        std::string kinds;
        for (size_t m = 0; m < 4; ++m)
            if (skipped_[m]) kinds += strf("%s%zu %s", kinds.empty() ? "" : ", ", skipped_[m], kNames[m]);
        warnKind(strf("%zu point/line primitive%s skipped (%s): luz renders triangles only", skipped,
                      skipped == 1 ? "" : "s", kinds.c_str()));
    }
    return std::move(scene_);
}

// What a file that is neither glTF JSON nor GLB most likely is, for the message (the first bytes
// of the common image formats, which newcomers give as the scene).
std::string notGltf(const std::vector<unsigned char>& bytes) {
    auto starts = [&](std::string_view magic) {
        return bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) == 0;
    };
    const char* kind = starts("\x89PNG") ? "a PNG image" : starts("\xFF\xD8\xFF") ? "a JPEG image"
                     : starts("\x76\x2F\x31\x01") ? "an OpenEXR image" : starts("GIF8") ? "a GIF image"
                     : bytes.empty() ? "an empty file" : nullptr;
    return std::string("not a glTF or GLB file") + (kind ? std::string(" (it is ") + kind + ")" : "") +
           ": luz reads glTF 2.0 scenes, SCENE.gltf (JSON) or SCENE.glb";
}

Scene loadUnchecked(const fs::path& file, const LoadLimits& limits, int sceneIndex) {
    std::error_code ec;
    if (fs::is_directory(file, ec))
        throw Error("a directory, not a glTF or GLB file: give the scene file (for example " +
                    (file / "cornell_box.gltf").lexically_normal().string() + ")");
    const std::vector<unsigned char> bytes = readFileCapped(file, limits.maxFileBytes);
    const ConfinedFolder folder(fs::absolute(file).parent_path(), limits.maxFileBytes);
    std::string extension = file.extension().string();
    for (char& c : extension) c = char(std::tolower(static_cast<unsigned char>(c)));
    const bool binary = (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) || extension == ".glb";

    if (!binary) {
        // glTF JSON is an object: after optional whitespace (and a UTF-8 byte-order mark) comes '{'.
        size_t k = bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF ? 3 : 0;
        while (k < bytes.size() && std::isspace(bytes[k])) ++k;
        if (k == bytes.size() || bytes[k] != '{') throw Error(notGltf(bytes));
    }
    std::string_view jsonText = binary ? checkGlb(bytes)
                                       : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) throw Error("file is too large for tinygltf (4 GiB)");
    json doc;
    try {
        doc = json::parse(jsonText.begin(), jsonText.end());
    } catch (const json::exception& e) {
        throw Error(strf("invalid JSON: %s", e.what()));
    }
    prescanGltf(doc, folder);
    doc = json();

    LoadContext context;
    context.folder = &folder;
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(deferImage, &context);
    loader.SetFsCallbacks(tinygltf::FsCallbacks{fileExists, expandFilePath, readWholeFile, nullptr, &context});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {
        ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()),
                                                  folder.root().string())
                    : loader.LoadASCIIFromString(&model, &err, &warn, jsonText.data(), unsigned(jsonText.size()),
                                                 folder.root().string());
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(strf("glTF parser: %s", e.what()));
    }
    if (!ok) throw Error("glTF parser: " + (err.empty() ? std::string("unknown error") : err));
    if (!warn.empty()) log::warn(file.string() + ": glTF parser: " + oneLine(warn));
    return SceneBuilder(model, file, limits, folder, context, sceneIndex).build();
}

}  // namespace

Scene loadScene(const std::filesystem::path& file, const LoadLimits& limits, int sceneIndex) {
    try {
        return loadUnchecked(file, limits, sceneIndex);
    } catch (const UsageError& e) {
        throw UsageError(file.string() + ": " + e.what());
    } catch (const std::bad_alloc&) {
        throw Error(file.string() + ": out of memory while loading");
    } catch (const std::exception& e) {
        throw Error(file.string() + ": " + oneLine(e.what()));
    }
}

}  // namespace luz
