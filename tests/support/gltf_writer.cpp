// Test glTF files made on the fly (see gltf_writer.h).
#include "support/gltf_writer.h"

#include <cmath>
#include <cstring>
#include <numbers>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

namespace luz::test {
namespace {

std::string base64(const std::string& in) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16;
        if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
        if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < in.size() ? table[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? table[v & 63] : '=';
    }
    return out;
}

}  // namespace

std::string gltfScene(const std::vector<GltfMesh>& meshes, const GltfCamera& camera) {
    using nlohmann::json;
    std::string bytes;
    json accessors = json::array(), views = json::array(), jmeshes = json::array(), materials = json::array(),
         nodes = json::array();
    std::vector<size_t> extra;  // meshes with NORMALs
    for (size_t m = 0; m < meshes.size(); ++m) {
        const GltfMesh& g = meshes[m];
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (const auto& p : g.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        const size_t posOffset = bytes.size();
        bytes.append(reinterpret_cast<const char*>(g.positions.data()), g.positions.size() * 12);
        const size_t idxOffset = bytes.size();
        bytes.append(reinterpret_cast<const char*>(g.indices.data()), g.indices.size() * 4);
        views.push_back({{"buffer", 0}, {"byteOffset", posOffset}, {"byteLength", g.positions.size() * 12}});
        views.push_back({{"buffer", 0}, {"byteOffset", idxOffset}, {"byteLength", g.indices.size() * 4}});
        accessors.push_back({{"bufferView", 2 * m}, {"componentType", 5126}, {"count", g.positions.size()},
                             {"type", "VEC3"}, {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}});
        accessors.push_back({{"bufferView", 2 * m + 1}, {"componentType", 5125}, {"count", g.indices.size()}, {"type", "SCALAR"}});
        materials.push_back({{"pbrMetallicRoughness",
                              {{"baseColorFactor", {g.baseColor.x, g.baseColor.y, g.baseColor.z, 1.0}},
                               {"metallicFactor", g.metallic},
                               {"roughnessFactor", g.roughness}}},
                             {"emissiveFactor", {g.emissive.x, g.emissive.y, g.emissive.z}}});
        json attributes = {{"POSITION", 2 * m}};
        if (!g.normals.empty()) {  // after every mesh's two views and accessors, numbered from the end
            attributes["NORMAL"] = 2 * meshes.size() + extra.size();
            extra.push_back(m);
        }
        const json primitive = {{"attributes", attributes}, {"indices", 2 * m + 1}, {"material", m}};
        jmeshes.push_back({{"primitives", json::array({primitive})}});
        json node = {{"mesh", m}};
        if (g.scale != glm::vec3(1.0f)) node["scale"] = {g.scale.x, g.scale.y, g.scale.z};
        nodes.push_back(node);
    }
    for (size_t m : extra) {  // the NORMAL accessors, one view each
        const GltfMesh& g = meshes[m];
        const size_t offset = bytes.size();
        bytes.append(reinterpret_cast<const char*>(g.normals.data()), g.normals.size() * 12);
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", g.normals.size() * 12}});
        accessors.push_back({{"bufferView", views.size() - 1}, {"componentType", 5126}, {"count", g.normals.size()}, {"type", "VEC3"}});
    }
    // Camera looks down its -z: rotation taking -z to the view direction, +y towards up.
    const glm::vec3 f = glm::normalize(camera.target - camera.eye);
    const glm::vec3 r = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::vec3 u = glm::cross(r, f);
    const glm::quat q = glm::quat_cast(glm::mat3(r, u, -f));
    nodes.push_back({{"camera", 0}, {"translation", {camera.eye.x, camera.eye.y, camera.eye.z}}, {"rotation", {q.x, q.y, q.z, q.w}}});
    json scene_nodes = json::array();
    for (size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
    json doc = {{"asset", {{"version", "2.0"}}},
                {"scene", 0},
                {"scenes", {{{"nodes", scene_nodes}}}},
                {"nodes", nodes},
                {"meshes", jmeshes},
                {"materials", materials},
                {"accessors", accessors},
                {"bufferViews", views},
                {"cameras", {{{"type", "perspective"}, {"perspective", {{"yfov", camera.yfov}, {"znear", 0.01}}}}}},
                {"buffers", {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}}};
    return doc.dump();
}

GltfMesh quadY(float x0, float z0, float x1, float z1, float y, bool up, glm::vec3 color) {
    GltfMesh m;
    m.baseColor = color;
    m.positions = {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}};
    // (x0,z0) -> (x1,z0) -> (x1,z1): cross((1,0,0), (0,0,1)) = -y, so this winding faces down.
    m.indices = up ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
    return m;
}

GltfMesh box(glm::vec3 lo, glm::vec3 hi, bool inward, glm::vec3 color) {
    GltfMesh m;
    m.baseColor = color;
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) m.positions.push_back({x ? hi.x : lo.x, y ? hi.y : lo.y, z ? hi.z : lo.z});
    // Faces as corner quads counter-clockwise seen from outside.
    const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces) {
        if (inward) m.indices.insert(m.indices.end(), {f[0], f[2], f[1], f[0], f[3], f[2]});
        else m.indices.insert(m.indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
    }
    return m;
}

GltfMesh uvSphere(glm::vec3 centre, float radius, int stacks, int slices, bool withNormals) {
    constexpr float kPi = std::numbers::pi_v<float>;
    GltfMesh m;
    for (int i = 0; i <= stacks; ++i)
        for (int j = 0; j <= slices; ++j) {
            const float theta = kPi * float(i) / float(stacks), phi = 2.0f * kPi * float(j) / float(slices);
            const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            m.positions.push_back(centre + radius * n);
            if (withNormals) m.normals.push_back(n);
        }
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const uint32_t a = uint32_t(i * (slices + 1) + j), b = a + uint32_t(slices + 1);
            if (i != 0) m.indices.insert(m.indices.end(), {a, a + 1, b});
            if (i != stacks - 1) m.indices.insert(m.indices.end(), {a + 1, b + 1, b});
        }
    return m;
}

}  // namespace luz::test
