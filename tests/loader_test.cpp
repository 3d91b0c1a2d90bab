// Scene loader: good scenes built on the fly (.gltf with data: URIs, external files, .glb) load into
// world space correctly; a table of hostile scenes each fails with its own one-line luz::Error.
#include <algorithm>
#include <sstream>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

std::string dataUri(const std::string& bytes, const std::string& mime = "application/octet-stream") {
    return "data:" + mime + ";base64," + base64(bytes);
}

std::string le32(uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string be32(uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string pngBytes(int w, int h) {
    std::vector<uint8_t> pixels(size_t(w * h * 4), 200);
    std::string out;
    stbi_write_png_to_func([](void* ctx, void* data, int size) {
        static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
    }, &out, w, h, 4, pixels.data(), w * 4);
    return out;
}

// A PNG signature and IHDR chunk claiming w x h (stb_image refuses such sizes without saying them).
std::string pngHeader(uint32_t w, uint32_t h) {
    return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + "IHDR" + be32(w) + be32(h) +
           std::string("\x08\x02\x00\x00\x00", 5) + be32(0);
}

struct Geometry {
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<uint32_t> indices = {0, 1, 2};
    int indexType = 5123;  // 5121, 5123, 5125, or 0 for no indices
    int mode = 4;
};

struct Built {
    json doc;
    std::string bin;
};

// One mesh, one node, one material; buffer 0 holds positions (bufferView 0) then indices (bufferView 1).
Built buildScene(const Geometry& g = {}) {
    Built b;
    b.bin.append(reinterpret_cast<const char*>(g.positions.data()), g.positions.size() * 4);
    const size_t positionBytes = b.bin.size();
    const int indexSize = g.indexType == 5121 ? 1 : g.indexType == 5123 ? 2 : 4;
    json prim = {{"attributes", {{"POSITION", 0}}}, {"material", 0}, {"mode", g.mode}};
    json views = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positionBytes}}});
    json accessors = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", g.positions.size() / 3},
                                   {"type", "VEC3"}}});
    if (g.indexType) {
        for (uint32_t i : g.indices) b.bin.append(reinterpret_cast<const char*>(&i), size_t(indexSize));
        views.push_back({{"buffer", 0}, {"byteOffset", positionBytes}, {"byteLength", b.bin.size() - positionBytes}});
        accessors.push_back({{"bufferView", 1}, {"componentType", g.indexType}, {"count", g.indices.size()},
                             {"type", "SCALAR"}});
        prim["indices"] = 1;
    }
    while (b.bin.size() % 4) b.bin += '\0';
    b.doc = {{"asset", {{"version", "2.0"}}},
             {"scene", 0},
             {"scenes", json::array({{{"nodes", json::array({0})}}})},
             {"nodes", json::array({{{"mesh", 0}}})},
             {"meshes", json::array({{{"name", "tri"}, {"primitives", json::array({prim})}}})},
             {"materials", json::array({{{"name", "grey"},
                                         {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}},
                                                                   {"metallicFactor", 0.0}}}}})},
             {"accessors", accessors},
             {"bufferViews", views},
             {"buffers", json::array({{{"byteLength", b.bin.size()}, {"uri", dataUri(b.bin)}}})}};
    return b;
}

std::string glbBytes(json doc, std::string bin) {
    doc["buffers"][0].erase("uri");
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    while (bin.size() % 4) bin += '\0';
    const uint32_t total = uint32_t(12 + 8 + text.size() + 8 + bin.size());
    return "glTF" + le32(2) + le32(total) + le32(uint32_t(text.size())) + "JSON" + text + le32(uint32_t(bin.size())) +
           std::string("BIN\0", 4) + bin;
}

fs::path writeScene(const fs::path& dir, const std::string& name, const std::string& text) {
    const fs::path file = dir / name;
    test::writeFile(file, text);
    return file;
}

std::string loadError(const fs::path& file, const LoadLimits& limits = {}) {
    try {
        loadScene(file, limits);
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("WRONG EXCEPTION TYPE: ") + e.what();
    }
    return "NO ERROR";
}

glm::vec3 triangleNormal(const TriangleMesh& m, size_t t) {
    const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                    c = m.positions[m.indices[3 * t + 2]];
    return glm::cross(b - a, c - a);
}

void expectVec(glm::vec3 actual, glm::vec3 expected, const char* what) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], 1e-5f) << what << " [" << i << "]";
}

const double kS = std::sqrt(0.5);  // sin and cos of 45 degrees, for quarter-turn quaternions

TEST(LoaderGood, IndexTypesAndNonIndexed) {
    const fs::path dir = test::scratchDir("loader_index_types");
    for (int type : {5121, 5123, 5125, 0}) {
        Geometry g;
        g.indexType = type;
        const Scene s = loadScene(writeScene(dir, "t" + std::to_string(type) + ".gltf", buildScene(g).doc.dump()));
        ASSERT_EQ(s.meshes.size(), 1u) << type;
        EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2})) << type;
        EXPECT_EQ(s.meshes[0].name, "tri");
        expectVec(s.meshes[0].positions[1], {1, 0, 0}, "vertex 1");
        EXPECT_EQ(s.triangleCount(), 1u);
        expectVec(s.bounds.min, {0, 0, 0}, "bounds.min");
        expectVec(s.bounds.max, {1, 1, 0}, "bounds.max");
        ASSERT_EQ(s.materials.size(), 1u);
        EXPECT_EQ(s.materials[0].name, "grey");
        expectVec(s.materials[0].rho, glm::vec3(0.5f), "rho");
    }
}

TEST(LoaderGood, NodeHierarchyTransformsToWorldSpace) {
    Built b = buildScene();
    b.doc["nodes"] = json::array(
        {{{"translation", {1, 2, 3}}, {"children", {1, 2}}},
         {{"rotation", {0, 0, kS, kS}}, {"scale", {2, 2, 2}}, {"mesh", 0}},  // quarter turn about +Z
         {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"mesh", 0}}});
    const Scene s = loadScene(writeScene(test::scratchDir("loader_hierarchy"), "h.gltf", b.doc.dump()));
    ASSERT_EQ(s.meshes.size(), 2u);
    // (1,0,0): scale -> (2,0,0), rotate -> (0,2,0), parent translate -> (1,4,3).
    expectVec(s.meshes[0].positions[1], {1, 4, 3}, "TRS child, vertex 1");
    expectVec(s.meshes[0].positions[2], {-1, 2, 3}, "TRS child, vertex 2");
    expectVec(s.meshes[1].positions[1], {12, 2, 3}, "matrix child, vertex 1");
    expectVec(s.bounds.min, {-1, 2, 3}, "bounds.min");
    expectVec(s.bounds.max, {12, 4, 3}, "bounds.max");
    EXPECT_GT(triangleNormal(s.meshes[0], 0).z, 0.0f);
}

TEST(LoaderGood, MirroringTransformFlipsTheWinding) {
    const fs::path dir = test::scratchDir("loader_mirror");
    Built b = buildScene();
    b.doc["nodes"][0]["scale"] = {-1, 1, 1};
    const Scene mirrored = loadScene(writeScene(dir, "m.gltf", b.doc.dump()));
    EXPECT_EQ(mirrored.meshes[0].indices, (std::vector<uint32_t>{0, 2, 1}));
    expectVec(mirrored.meshes[0].positions[1], {-1, 0, 0}, "mirrored vertex");
    // The front face still faces the mirror image of the local front normal (+Z stays +Z).
    EXPECT_GT(triangleNormal(mirrored.meshes[0], 0).z, 0.0f);

    // Two mirrors cancel: no flip.
    b.doc["nodes"] = json::array({{{"scale", {1, -1, 1}}, {"children", {1}}}, {{"scale", {-1, 1, 1}}, {"mesh", 0}}});
    const Scene twice = loadScene(writeScene(dir, "m2.gltf", b.doc.dump()));
    EXPECT_EQ(twice.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(LoaderGood, StripsAndFansKeepCounterClockwiseFronts) {
    const fs::path dir = test::scratchDir("loader_strips");
    for (int mode : {5, 6}) {
        Geometry g;
        g.indexType = 0;
        g.mode = mode;
        g.positions = mode == 5 ? std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}
                                : std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
        const Scene s = loadScene(writeScene(dir, "s" + std::to_string(mode) + ".gltf", buildScene(g).doc.dump()));
        ASSERT_EQ(s.triangleCount(), 2u) << "mode " << mode;
        for (size_t t = 0; t < 2; ++t) EXPECT_GT(triangleNormal(s.meshes[0], t).z, 0.0f) << mode << " " << t;
    }
}

// Sparse accessors (glTF 2.0 3.6.2.3): substitutions over a dense base, and over an all-zero base
// without a bufferView.
TEST(LoaderGood, SparseAccessorsSubstituteTheirValues) {
    const fs::path dir = test::scratchDir("loader_sparse");
    Geometry g;
    g.positions = {0, 0, 0, 5, 5, 5, 0, 1, 0};  // vertex 1 is replaced by (1, 0, 0)
    Built b = buildScene(g);
    const size_t base = b.bin.size();
    const uint16_t target = 1;
    const float value[3] = {1, 0, 0};
    b.bin.append(reinterpret_cast<const char*>(&target), 2);
    b.bin.append(2, '\0');
    b.bin.append(reinterpret_cast<const char*>(value), 12);
    b.doc["buffers"][0] = {{"byteLength", b.bin.size()}, {"uri", dataUri(b.bin)}};
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", base}, {"byteLength", 2}});
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", base + 4}, {"byteLength", 12}});
    b.doc["accessors"][0]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", 2}, {"componentType", 5123}}},
                                       {"values", {{"bufferView", 3}}}};
    const Scene dense = loadScene(writeScene(dir, "dense.gltf", b.doc.dump()));
    expectVec(dense.meshes[0].positions[1], {1, 0, 0}, "substituted vertex");
    expectVec(dense.meshes[0].positions[2], {0, 1, 0}, "kept vertex");

    // No bufferView: zeros, then the substitution (the other two vertices stay at the origin, so
    // move vertex 2 with a second substitution to keep a triangle).
    const size_t more = b.bin.size();
    const uint16_t targets[2] = {1, 2};
    const float values[6] = {1, 0, 0, 0, 1, 0};
    b.bin.append(reinterpret_cast<const char*>(targets), 4);
    b.bin.append(reinterpret_cast<const char*>(values), 24);
    b.doc["buffers"][0] = {{"byteLength", b.bin.size()}, {"uri", dataUri(b.bin)}};
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", more}, {"byteLength", 4}});
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", more + 4}, {"byteLength", 24}});
    b.doc["accessors"][0].erase("bufferView");
    b.doc["accessors"][0]["sparse"] = {{"count", 2},
                                       {"indices", {{"bufferView", 4}, {"componentType", 5123}}},
                                       {"values", {{"bufferView", 5}}}};
    const Scene zero = loadScene(writeScene(dir, "zero.gltf", b.doc.dump()));
    expectVec(zero.meshes[0].positions[0], {0, 0, 0}, "zero vertex");
    expectVec(zero.meshes[0].positions[1], {1, 0, 0}, "sparse vertex 1");
    expectVec(zero.meshes[0].positions[2], {0, 1, 0}, "sparse vertex 2");
}

// KHR_mesh_quantization: integer positions, normalized ([0, 1] or [-1, 1]) or not.
TEST(LoaderGood, QuantizedAndNormalizedPositions) {
    const fs::path dir = test::scratchDir("loader_quantized");
    struct Case {
        int componentType;
        bool normalized;
        std::vector<int> raw;  // three vertices
        std::vector<float> expected;
    };
    const std::vector<Case> cases = {
        {5121, true, {0, 0, 0, 255, 0, 0, 0, 255, 0}, {0, 0, 0, 1, 0, 0, 0, 1, 0}},
        {5120, true, {0, 0, 0, 127, 0, 0, 0, -128, 0}, {0, 0, 0, 1, 0, 0, 0, -1, 0}},
        {5123, true, {0, 0, 0, 65535, 0, 0, 0, 32768, 0}, {0, 0, 0, 1, 0, 0, 0, 32768.0f / 65535.0f, 0}},
        {5122, false, {0, 0, 0, 3, 0, 0, 0, -2, 0}, {0, 0, 0, 3, 0, 0, 0, -2, 0}},
    };
    for (const Case& c : cases) {
        Built b = buildScene();
        const int size = c.componentType <= 5121 ? 1 : 2;
        std::string bytes;
        for (size_t v = 0; v < 3; ++v) {  // each vertex padded to 4-byte alignment (glTF 3.6.2.4)
            for (size_t k = 0; k < 3; ++k) {
                const int x = c.raw[3 * v + k];
                bytes.append(reinterpret_cast<const char*>(&x), size_t(size));  // little-endian low bytes
            }
            while (bytes.size() % 4) bytes += '\0';
        }
        const size_t offset = b.bin.size();
        b.bin += bytes;
        b.doc["buffers"][0] = {{"byteLength", b.bin.size()}, {"uri", dataUri(b.bin)}};
        b.doc["bufferViews"].push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}, {"byteStride", bytes.size() / 3}});
        b.doc["accessors"][0] = {{"bufferView", 2}, {"componentType", c.componentType}, {"normalized", c.normalized},
                                 {"count", 3}, {"type", "VEC3"}};
        b.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
        b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
        const int before = log::warningCount();
        const Scene s = loadScene(writeScene(dir, "q" + std::to_string(c.componentType) + ".gltf", b.doc.dump()));
        EXPECT_EQ(log::warningCount(), before) << "KHR_mesh_quantization is honoured, not warned about";
        for (size_t v = 0; v < 3; ++v)
            expectVec(s.meshes[0].positions[v], {c.expected[3 * v], c.expected[3 * v + 1], c.expected[3 * v + 2]},
                      "quantized vertex");
    }
}

// Several scenes: the file's `scene` by default, any by index, and a missing one is a usage error
// that says how many there are.
TEST(LoaderGood, SceneChoice) {
    Built b = buildScene();
    b.doc["nodes"].push_back({{"mesh", 0}, {"translation", {0, 0, 5}}});
    b.doc["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {1}}}});
    b.doc["scene"] = 1;
    const fs::path file = writeScene(test::scratchDir("loader_scenes"), "two.gltf", b.doc.dump());
    const Scene byDefault = loadScene(file);
    EXPECT_EQ(byDefault.sceneIndex, 1u);
    EXPECT_EQ(byDefault.sceneCount, 2u);
    EXPECT_FLOAT_EQ(byDefault.bounds.min.z, 5.0f);
    const Scene first = loadScene(file, {}, 0);
    EXPECT_EQ(first.sceneIndex, 0u);
    EXPECT_FLOAT_EQ(first.bounds.min.z, 0.0f);
    try {
        loadScene(file, {}, 2);
        ADD_FAILURE() << "--scene 2 of 2 loaded";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--scene 2: the file has 2 scenes (0..1)"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("two.gltf"), std::string::npos) << e.what();
    }
}

// Skins render in the bind pose (the stored positions; the skinned node's own transform is
// ignored, glTF 2.0 3.7.3.3) and morph targets are left out, each with one warning.
TEST(LoaderGood, SkinsAndMorphTargetsRenderInTheBindPose) {
    Built b = buildScene();
    b.doc["nodes"] = json::array({{{"mesh", 0}, {"skin", 0}, {"translation", {0, 0, 7}}}, {{"name", "joint"}}});
    b.doc["scenes"][0]["nodes"] = {0, 1};
    b.doc["skins"] = json::array({{{"joints", {1}}}});
    b.doc["meshes"][0]["primitives"][0]["targets"] = json::array({{{"POSITION", 0}}});
    const int before = log::warningCount();
    const Scene s = loadScene(writeScene(test::scratchDir("loader_skin"), "skin.gltf", b.doc.dump()));
    EXPECT_EQ(log::warningCount() - before, 2);
    expectVec(s.meshes[0].positions[1], {1, 0, 0}, "bind pose vertex");
}

// KHR_texture_transform: the extension's own example (offset [0, 1], rotation pi/2, scale 0.5)
// "utilizes only the lower left quadrant of the source image, rotated clockwise 90 degrees": the
// unit square's corners land on [0, 0.5] x [0.5, 1]. texCoord in the extension overrides the
// textureInfo's; the texture's TEXCOORD set is read per vertex.
TEST(LoaderGood, TextureTransformFollowsTheExtensionsExample) {
    Built b = buildScene();
    const std::string png = pngBytes(2, 2);
    const float uv[6] = {0, 0, 1, 0, 0, 1};
    const size_t uvOffset = b.bin.size();
    b.bin.append(reinterpret_cast<const char*>(uv), sizeof uv);
    const size_t pngOffset = b.bin.size();
    b.bin += png;
    while (b.bin.size() % 4) b.bin += '\0';
    b.doc["buffers"][0] = {{"byteLength", b.bin.size()}, {"uri", dataUri(b.bin)}};
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", uvOffset}, {"byteLength", sizeof uv}});
    b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", pngOffset}, {"byteLength", png.size()}});
    b.doc["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}});
    b.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = 2;
    b.doc["images"] = json::array({{{"bufferView", 3}, {"mimeType", "image/png"}}});
    b.doc["textures"] = json::array({{{"source", 0}}});
    b.doc["extensionsUsed"] = {"KHR_texture_transform"};
    b.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
        {"index", 0},
        {"extensions",
         {{"KHR_texture_transform",
           {{"offset", {0, 1}}, {"rotation", 1.57079632679}, {"scale", {0.5, 0.5}}, {"texCoord", 1}}}}}};
    const Scene s = loadScene(writeScene(test::scratchDir("loader_texture_transform"), "t.gltf", b.doc.dump()));
    const TextureRef& ref = s.materials[0].baseColorTexture;
    ASSERT_TRUE(ref.used());
    EXPECT_EQ(ref.texCoord, 1u);
    ASSERT_EQ(s.images.size(), 1u);
    EXPECT_EQ(s.images[0].width, 2u);
    ASSERT_GT(s.meshes[0].texcoords.size(), 1u);
    EXPECT_EQ(s.meshes[0].texcoords[1].size(), 3u);
    auto map = [&](float u, float v) { return glm::vec2(ref.uvTransform * glm::vec3(u, v, 1.0f)); };
    auto expect2 = [](glm::vec2 a, glm::vec2 e, const char* what) {
        EXPECT_NEAR(a.x, e.x, 1e-6f) << what;
        EXPECT_NEAR(a.y, e.y, 1e-6f) << what;
    };
    expect2(map(0, 0), {0.0f, 1.0f}, "(0, 0)");
    expect2(map(1, 0), {0.0f, 0.5f}, "(1, 0)");
    expect2(map(0, 1), {0.5f, 1.0f}, "(0, 1)");
    expect2(map(1, 1), {0.5f, 0.5f}, "(1, 1)");
}

TEST(LoaderGood, CamerasAndPunctualLights) {
    Built b = buildScene();
    json& d = b.doc;
    d["cameras"] = json::array(
        {{{"type", "perspective"},
          {"perspective", {{"yfov", 0.6}, {"aspectRatio", 1.5}, {"znear", 0.1}, {"zfar", 50.0}}}},
         {{"type", "orthographic"}, {"orthographic", {{"xmag", 1.0}, {"ymag", 1.0}, {"znear", 0.1}, {"zfar", 9.0}}}}});
    auto light = [](int i) { return json{{"KHR_lights_punctual", {{"light", i}}}}; };
    d["nodes"] = json::array({{{"mesh", 0}},
                              {{"camera", 0}, {"translation", {0, 1, 5}}, {"rotation", {0, kS, 0, kS}}},
                              {{"camera", 1}},
                              {{"translation", {0, 3, 0}}, {"extensions", light(0)}},
                              {{"rotation", {-kS, 0, 0, kS}}, {"extensions", light(1)}},
                              {{"extensions", light(2)}}});
    d["scenes"][0]["nodes"] = {0, 1, 2, 3, 4, 5};
    d["extensionsUsed"] = {"KHR_lights_punctual"};
    d["extensions"] = {{"KHR_lights_punctual",
                        {{"lights", json::array({{{"type", "point"}, {"name", "bulb"}, {"color", {1, 0.5, 0.25}},
                                                  {"intensity", 4.0}},
                                                 {{"type", "spot"}, {"intensity", 2.0},
                                                  {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
                                                 {{"type", "directional"}, {"intensity", 3.0}}})}}}};
    const int warningsBefore = log::warningCount();
    const Scene s = loadScene(writeScene(test::scratchDir("loader_cameras"), "c.gltf", d.dump()));
    EXPECT_EQ(log::warningCount() - warningsBefore, 1);  // the orthographic camera, skipped
    ASSERT_EQ(s.cameras.size(), 1u);
    const Camera& c = s.cameras[0];
    expectVec(c.position, {0, 1, 5}, "camera position");
    expectVec(c.forward, {-1, 0, 0}, "camera forward");  // -Z turned a quarter about +Y
    expectVec(c.up, {0, 1, 0}, "camera up");
    EXPECT_FLOAT_EQ(c.yfov, 0.6f);
    EXPECT_FLOAT_EQ(c.aspectRatio, 1.5f);
    EXPECT_FLOAT_EQ(c.znear, 0.1f);
    EXPECT_FLOAT_EQ(c.zfar, 50.0f);

    ASSERT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.lights[0].type, LightType::point);
    EXPECT_EQ(s.lights[0].name, "bulb");
    expectVec(s.lights[0].position, {0, 3, 0}, "point position");
    expectVec(s.lights[0].intensity, {4, 2, 1}, "point intensity");
    EXPECT_EQ(s.lights[1].type, LightType::spot);
    expectVec(s.lights[1].direction, {0, -1, 0}, "spot direction");
    expectVec(s.lights[1].intensity, {2, 2, 2}, "spot intensity");
    EXPECT_FLOAT_EQ(s.lights[1].innerConeAngle, 0.2f);
    EXPECT_FLOAT_EQ(s.lights[1].outerConeAngle, 0.5f);
    EXPECT_EQ(s.lights[2].type, LightType::directional);
    expectVec(s.lights[2].direction, {0, 0, -1}, "directional direction");
    expectVec(s.lights[2].intensity, {3, 3, 3}, "directional intensity");
}

TEST(LoaderGood, GlbRoundTrip) {
    const fs::path dir = test::scratchDir("loader_glb");
    Geometry g;
    g.positions = {0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 1};
    g.indices = {0, 1, 2, 2, 1, 3};
    const Built b = buildScene(g);
    const Scene text = loadScene(writeScene(dir, "a.gltf", b.doc.dump()));
    const Scene binary = loadScene(writeScene(dir, "a.glb", glbBytes(b.doc, b.bin)));
    ASSERT_EQ(binary.meshes.size(), 1u);
    EXPECT_EQ(binary.meshes[0].indices, text.meshes[0].indices);
    EXPECT_EQ(binary.meshes[0].positions, text.meshes[0].positions);
    EXPECT_EQ(binary.triangleCount(), 2u);
    expectVec(binary.bounds.max, {2, 2, 1}, "bounds.max");
}

TEST(LoaderGood, ExternalBuffersAndImagesInsideTheFolder) {
    const fs::path dir = test::scratchDir("loader_external");
    Built b = buildScene();
    test::writeFile(dir / "data" / "tri file.bin", b.bin);
    b.doc["buffers"][0]["uri"] = "data/tri%20file.bin";
    const std::string png = pngBytes(3, 2);
    test::writeFile(dir / "tex.png", png);
    b.doc["buffers"].push_back({{"byteLength", png.size()}, {"uri", dataUri(png)}});
    b.doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", png.size()}});
    b.doc["images"] = json::array({{{"uri", "tex.png"}},
                                   {{"uri", dataUri(png, "image/png")}},
                                   {{"bufferView", 2}, {"mimeType", "image/png"}}});
    b.doc["textures"] = json::array({{{"source", 0}}, {{"source", 2}}});
    const fs::path file = writeScene(dir, "e.gltf", b.doc.dump());
    const Scene s = loadScene(file);
    EXPECT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.source, file);

    // The same images fail once the limits are below their size, before decoding.
    LoadLimits small;
    small.maxImageSide = 2;
    EXPECT_NE(loadError(file, small).find("image 0: file 'tex.png': 3 x 2 exceeds the limit of 2 pixels a side"), std::string::npos);
    small = {};
    small.maxImagePixels = 5;
    EXPECT_NE(loadError(file, small).find("image 0: file 'tex.png': 3 x 2 exceeds the limit of 5 pixels"), std::string::npos);
    small = {};
    small.maxFileBytes = 100;
    EXPECT_NE(loadError(file, small).find("over the limit of 100"), std::string::npos);
}

TEST(LoaderGood, DefaultMaterialWarningsAndSkippedPrimitives) {
    Built b = buildScene();
    json prim = b.doc["meshes"][0]["primitives"][0];
    prim.erase("material");
    json lines = prim;
    lines["mode"] = 1;
    b.doc["meshes"][0]["primitives"] = json::array({prim, lines, lines});
    b.doc["extensionsUsed"] = {"EXT_luz_test_unknown"};
    const int before = log::warningCount();
    const Scene s = loadScene(writeScene(test::scratchDir("loader_default"), "d.gltf", b.doc.dump()));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.materials.size(), 2u);  // "grey" (unused) and the glTF default material
    EXPECT_EQ(s.meshes[0].material, 1u);
    expectVec(s.materials[1].rho, glm::vec3(0.999f), "default material rho");  // 1 clamped
    EXPECT_FLOAT_EQ(s.materials[1].metallic, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[1].roughness, 1.0f);
    // The unknown extension, the lines (once for two primitives), the clamp.
    EXPECT_EQ(log::warningCount() - before, 3);
}

struct BadCase {
    std::string name;    // the scene file is <name>.gltf
    std::string phrase;  // what the message must say
    std::function<void(json&, const fs::path&)> edit;
    Geometry geometry{};
    std::function<std::string(std::string)> text{};  // edits the final JSON text
};

Geometry withPositions(std::vector<float> p) {
    Geometry g;
    g.positions = std::move(p);
    return g;
}

Geometry withIndices(std::vector<uint32_t> i) {
    Geometry g;
    g.indices = std::move(i);
    return g;
}

void addImage(json& d, const std::string& bytes) {
    d["buffers"].push_back({{"byteLength", bytes.size()}, {"uri", dataUri(bytes)}});
    d["bufferViews"].push_back({{"buffer", 1}, {"byteLength", bytes.size()}});
    d["images"] = json::array({{{"bufferView", 2}, {"mimeType", "image/png"}}});
}

std::vector<BadCase> badCases() {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    auto buffer = [](const std::string& uri) { return [uri](json& d, const fs::path&) { d["buffers"][0]["uri"] = uri; }; };
    auto pbr = [](const char* key, json v) {
        return [key, v](json& d, const fs::path&) { d["materials"][0]["pbrMetallicRoughness"][key] = v; };
    };
    auto ext = [](const char* name, const char* key, double v) {
        return [=](json& d, const fs::path&) { d["materials"][0]["extensions"][name][key] = v; };
    };
    auto none = [](json&, const fs::path&) {};
    return {
        {"view_past_buffer", "bufferView 0: byteOffset 0 + byteLength 1000 exceeds buffer 0 (44 bytes)",
         [](json& d, const fs::path&) { d["bufferViews"][0]["byteLength"] = 1000; }},
        {"count_2_32", "accessor 0 (POSITION of mesh 0 primitive 0): count 4294967295 x stride 12",
         [](json& d, const fs::path&) { d["accessors"][0]["count"] = 4294967295u; }},
        {"count_stride_past_view", "count 4 x stride 12 from byteOffset 0 exceeds bufferView 0 (36 bytes)",
         [](json& d, const fs::path&) { d["accessors"][0]["count"] = 4; }},
        {"offset_past_view", "from byteOffset 4 exceeds bufferView 0",
         [](json& d, const fs::path&) { d["accessors"][0]["byteOffset"] = 4; }},
        {"index_past_vertices", "index 7 at element 2 is out of range (vertex count 3)", none, withIndices({0, 1, 7})},
        {"nan_position", "element 1 is not finite (nan", none, withPositions({0, 0, 0, nan, 0, 0, 0, 1, 0})},
        {"inf_position", "element 2 is not finite (0, inf", none, withPositions({0, 0, 0, 1, 0, 0, 0, inf, 0})},
        {"own_child", "node 0 is its own child", [](json& d, const fs::path&) { d["nodes"][0]["children"] = {0}; }},
        {"two_node_cycle", "node cycle",
         [](json& d, const fs::path&) { d["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}}); }},
        {"two_parents", "node 2 has two parents (nodes 0 and 1)",
         [](json& d, const fs::path&) {
             d["nodes"] = json::array({{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}});
             d["scenes"][0]["nodes"] = {0, 1};
         }},
        {"base_color_1_5", "material 'grey': baseColorFactor[0] = 1.5 is outside [0, 1]",
         pbr("baseColorFactor", {1.5, 0.5, 0.5, 1.0})},
        {"nan_metallic", "invalid JSON", pbr("metallicFactor", 0.123),  // JSON has no NaN: a parse error
         {}, [](std::string t) { return t.replace(t.find("0.123"), 5, "NaN"); }},
        {"deep_extras", "JSON nests deeper than 100 levels", none, {},  // tinygltf would recurse off the stack
         [](std::string t) { return t.insert(1, "\"extras\":" + std::string(100000, '[') + std::string(100000, ']') + ","); }},
        {"huge_metallic", "number overflow", pbr("metallicFactor", 0.123), {},
         [](std::string t) { return t.replace(t.find("0.123"), 5, "1e400"); }},
        {"negative_roughness", "roughnessFactor = -0.5 is outside [0, 1]", pbr("roughnessFactor", -0.5)},
        {"transmission_2", "transmissionFactor = 2 is outside", ext("KHR_materials_transmission", "transmissionFactor", 2)},
        {"ior_below_1", "ior = 0.5 must be finite and >= 1", ext("KHR_materials_ior", "ior", 0.5)},
        {"negative_strength", "emissiveStrength = -1 must be", ext("KHR_materials_emissive_strength", "emissiveStrength", -1)},
        {"emissive_2", "emissiveFactor[0] = 2 is outside",
         [](json& d, const fs::path&) { d["materials"][0]["emissiveFactor"] = {2, 0, 0}; }},
        {"dotdot_uri", "buffer 0: uri '../../etc/passwd' resolves outside the scene folder", buffer("../../etc/passwd")},
        {"absolute_uri", "buffer 0: uri '/dev/zero' is an absolute path", buffer("/dev/zero")},
        {"percent_uri", "uri '%2e%2e/%2e%2e/etc/passwd' resolves outside the scene folder",
         buffer("%2e%2e/%2e%2e/etc/passwd")},
        {"file_scheme_uri", "has a URI scheme", buffer("file:///etc/passwd")},
        {"backtick_uri", "uri '`touch PWNED`.bin' not found", buffer("`touch PWNED`.bin")},
        {"dollar_uri", "not found", buffer("$(touch PWNED).bin")},
        {"missing_buffer", "buffer 0: uri 'missing.bin' not found", buffer("missing.bin")},
        {"symlink_out", "uri 'link.bin' resolves outside the scene folder",
         [](json& d, const fs::path& dir) {
             fs::create_symlink("/etc/passwd", dir / "link.bin");
             d["buffers"][0]["uri"] = "link.bin";
         }},
        {"directory_uri", "uri 'adir' is not a regular file",
         [](json& d, const fs::path& dir) {
             fs::create_directories(dir / "adir");
             d["buffers"][0]["uri"] = "adir";
         }},
        {"short_bin", "File size mismatch",
         [](json& d, const fs::path& dir) {
             test::writeFile(dir / "short.bin", "0123456789");
             d["buffers"][0]["uri"] = "short.bin";
         }},
        {"image_view_past_buffer", "image 0: bufferView 2 (byteOffset 40 + byteLength 100) exceeds buffer 0 (44 bytes)",
         [](json& d, const fs::path&) {
             d["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 40}, {"byteLength", 100}});
             d["images"] = json::array({{{"bufferView", 2}, {"mimeType", "image/png"}}});
         }},
        {"gif_as_png", "image 0: not a PNG or JPEG",
         [](json& d, const fs::path&) {
             d["images"] = json::array({{{"uri", dataUri(std::string("GIF89a\1\0\1\0\0\0\0;", 13), "image/png")}}});
         }},
        {"png_65535", "image 0: file 'huge.png': 65535 x 65535 exceeds the limit of 16384 pixels a side",
         [](json& d, const fs::path& dir) {
             test::writeFile(dir / "huge.png", pngHeader(65535, 65535));
             d["images"] = json::array({{{"uri", "huge.png"}}});
         }},
        {"truncated_png", "image 0: cannot decode PNG",
         [](json& d, const fs::path&) { addImage(d, pngBytes(4, 4).substr(0, 40)); }},
        {"image_missing", "image 0: uri 'gone.png' not found",
         [](json& d, const fs::path&) { d["images"] = json::array({{{"uri", "gone.png"}}}); }},
        {"image_file_corrupt", "image 0: file 'corrupt.png': cannot decode PNG", [](json& d, const fs::path& dir) {
             test::writeFile(dir / "corrupt.png", pngBytes(4, 4).substr(0, 40));  // truncated inside IDAT
             d["images"] = json::array({{{"uri", "corrupt.png"}}});
             d["textures"] = json::array({{{"source", 0}}});
             d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
         }},
        {"image_file_corrupt_named", "corrupt2.png': cannot decode PNG", [](json& d, const fs::path& dir) {
             test::writeFile(dir / "corrupt2.png", pngBytes(4, 4).substr(0, 40));
             d["images"] = json::array({{{"uri", "corrupt2.png"}}});
         }},
        {"image_outside", "image 0: uri '../x.png' resolves outside",
         [](json& d, const fs::path&) { d["images"] = json::array({{{"uri", "../x.png"}}}); }},
        {"lines_only", "nothing to draw: scene 0 has no triangles (1 point/line primitive skipped)", none, [] { Geometry g; g.mode = 1; return g; }()},
        {"empty_scene", "nothing to draw: scene 0 has no triangles", [](json& d, const fs::path&) { d["scenes"][0]["nodes"] = json::array(); }},
        {"no_scene", "no scene",
         [](json& d, const fs::path&) {
             d.erase("scenes");
             d.erase("scene");
         }},
        {"draco_required", "required extension 'KHR_draco_mesh_compression' is not supported",
         [](json& d, const fs::path&) {
             d["extensionsUsed"] = {"KHR_draco_mesh_compression"};
             d["extensionsRequired"] = {"KHR_draco_mesh_compression"};
         }},
        {"sparse_not_increasing", "sparse index 0 at 1 is out of range or not increasing",
         [](json& d, const fs::path&) {  // indices bufferView 1 holds 0, 1, 2 as shorts: take 2 bytes from 2
             d["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 4}});
             d["accessors"][0]["sparse"] = {{"count", 2},
                                            {"indices", {{"bufferView", 2}, {"componentType", 5123}}},
                                            {"values", {{"bufferView", 0}}}};
         },
         withIndices({0, 0, 1})},
        {"sparse_values_past_view", "sparse values: 3 x 12 bytes from byteOffset 12 exceed bufferView 0 (36 bytes)",
         [](json& d, const fs::path&) {
             d["accessors"][0]["sparse"] = {{"count", 3},
                                            {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                            {"values", {{"bufferView", 0}, {"byteOffset", 12}}}};
         }},
        {"sparse_count_past_accessor", "sparse count 4 is not in [1, 3]",
         [](json& d, const fs::path&) {
             d["accessors"][0]["sparse"] = {{"count", 4},
                                            {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                            {"values", {{"bufferView", 0}}}};
         }},
        {"zero_accessor_huge", "count 4294967295 without a bufferView is not in [1, 16777216]",
         [](json& d, const fs::path&) {
             d["accessors"][0].erase("bufferView");
             d["accessors"][0]["count"] = 4294967295u;
             d["accessors"][0]["sparse"] = {{"count", 1},
                                            {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                            {"values", {{"bufferView", 0}}}};
         }},
        {"normalized_float", "a float accessor cannot be normalized",
         [](json& d, const fs::path&) { d["accessors"][0]["normalized"] = true; }},
        {"texture_sampler_missing", "texture 0: sampler 3 does not exist",
         [](json& d, const fs::path&) { d["textures"] = json::array({{{"sampler", 3}}}); }},
        {"texture_transform_bad_scale", "baseColorTexture KHR_texture_transform.scale must be 2 finite number(s)",
         [](json& d, const fs::path&) {
             addImage(d, pngBytes(2, 2));
             d["textures"] = json::array({{{"source", 0}}});
             d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
                 {"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {1}}}}}}};
         }},
        {"skin_missing", "node 0: skin 4 does not exist", [](json& d, const fs::path&) { d["nodes"][0]["skin"] = 4; }},
        {"missing_position", "mesh 0 primitive 0: no POSITION attribute",
         [](json& d, const fs::path&) { d["meshes"][0]["primitives"][0]["attributes"] = {{"NORMAL", 0}}; }},
        {"position_vec2", "must be VEC3 float, not VEC2 float",
         [](json& d, const fs::path&) { d["accessors"][0]["type"] = "VEC2"; }},
        {"bad_material_index", "mesh 0 primitive 0: material 5 does not exist",
         [](json& d, const fs::path&) { d["meshes"][0]["primitives"][0]["material"] = 5; }},
        {"unknown_mode", "unknown mode 9", [](json& d, const fs::path&) { d["meshes"][0]["primitives"][0]["mode"] = 9; }},
        {"bad_default_scene", "default scene 3 does not exist", [](json& d, const fs::path&) { d["scene"] = 3; }},
        {"not_gltf_2", "only glTF 2.0", [](json& d, const fs::path&) { d["asset"]["version"] = "1.0"; }},
        {"bad_yfov", "camera 0: yfov 4 is not in (0, pi)",
         [](json& d, const fs::path&) {
             d["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 4.0}, {"znear", 0.1}}}}});
             d["nodes"].push_back({{"camera", 0}});
             d["scenes"][0]["nodes"].push_back(1);
         }},
    };
}

bool anyPwned(const fs::path& dir) {
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.path().filename().string().find("PWNED") != std::string::npos) return true;
    return false;
}

// As a user meets a bad scene: `luz render` exits 1 with one error line naming the file (a warning
// about what was skipped on the way may precede it) and writes nothing.
void expectCliRejects(const fs::path& file, const fs::path& dir, const std::string& name) {
    const fs::path out = dir / (name + "_out.exr");
    const auto run = test::runLuz("render " + file.string() + " -o " + out.string() + " --quiet --width 16");
    EXPECT_EQ(run.exitCode, 1) << name << ": " << run.output;
    size_t errorLines = 0;
    std::istringstream lines(run.output);
    for (std::string line; std::getline(lines, line);) errorLines += line.find("warning:") == std::string::npos;
    EXPECT_EQ(errorLines, 1u) << name << ": " << run.output;
    EXPECT_NE(run.output.find(file.string()), std::string::npos) << name << ": " << run.output;
    EXPECT_FALSE(fs::exists(out) || fs::exists(fs::path(out).replace_extension(".png"))) << name;
}

TEST(LoaderBad, EachHostileSceneFailsForItsOwnReason) {
    const fs::path root = test::scratchDir("loader_bad");
    const bool pwnedBefore = fs::exists("PWNED");
    for (const BadCase& c : badCases()) {
        const fs::path dir = root / c.name;
        fs::create_directories(dir);
        Built b = buildScene(c.geometry);
        c.edit(b.doc, dir);
        std::string text = b.doc.dump();
        if (c.text) text = c.text(text);
        const fs::path file = writeScene(dir, c.name + ".gltf", text);
        const std::string message = loadError(file);
        EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << c.name << ": " << message;
        EXPECT_NE(message.find(c.phrase), std::string::npos) << c.name << ": " << message << "\n  wanted: " << c.phrase;
        EXPECT_EQ(message.find('\n'), std::string::npos) << c.name << ": not one line: " << message;
        expectCliRejects(file, dir, c.name);
    }
    EXPECT_FALSE(anyPwned(root));
    EXPECT_FALSE(!pwnedBefore && fs::exists("PWNED"));
}

TEST(LoaderBad, HostileGlbContainers) {
    const fs::path dir = test::scratchDir("loader_bad_glb");
    const Built b = buildScene();
    const std::string good = glbBytes(b.doc, b.bin);
    const size_t binHeader = 20 + size_t(*reinterpret_cast<const uint32_t*>(good.data() + 12));
    auto patch = [&](size_t at, uint32_t v) { std::string s = good; std::memcpy(s.data() + at, &v, 4); return s; };
    const uint32_t binLength = *reinterpret_cast<const uint32_t*>(good.data() + binHeader);
    struct Case {
        std::string name, bytes, phrase;
    };
    const std::vector<Case> cases = {
        {"json_chunk_huge", patch(12, 0xFFFFFFF0u), "GLB: chunk 0 length 4294967280 exceeds"},
        {"bin_chunk_huge", patch(binHeader, 0xFFFFFFF0u), "GLB: chunk 1 length 4294967280 exceeds"},
        // tinygltf alone accepts this one (it forgets the 8-byte chunk header) and reads past the end.
        {"bin_chunk_8_over", patch(binHeader, binLength + 8), "GLB: chunk 1 length 52 exceeds the 44 bytes left"},
        {"length_mismatch", patch(8, uint32_t(good.size() + 4)), "does not match the file size"},
        {"trailing_bytes", good + std::string(4, '\0'), "does not match the file size"},
        {"version_1", patch(4, 1), "GLB: version 1 is not supported"},
        {"bad_magic", "glTX" + good.substr(4), "GLB: bad magic"},
        {"truncated", good.substr(0, 10), "shorter than the 12-byte header"},
        {"first_chunk_bin", patch(16, 0x004E4942u), "the first chunk is not JSON"},
    };
    EXPECT_EQ(loadScene(writeScene(dir, "good.glb", good)).triangleCount(), 1u);
    for (const Case& c : cases) {
        const fs::path file = writeScene(dir, c.name + ".glb", c.bytes);
        const std::string message = loadError(file);
        EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << c.name << ": " << message;
        EXPECT_NE(message.find(c.phrase), std::string::npos) << c.name << ": " << message << "\n  wanted: " << c.phrase;
        expectCliRejects(file, dir, c.name);
    }
}

TEST(LoaderBad, MissingOrSpecialSceneFiles) {
    const fs::path dir = test::scratchDir("loader_bad_files");
    EXPECT_NE(loadError(dir / "nope.gltf").find("nope.gltf: cannot open"), std::string::npos);
    EXPECT_NE(loadError(dir).find("a directory, not a glTF or GLB file"), std::string::npos);
    EXPECT_NE(loadError("/dev/zero").find("/dev/zero: not a regular file"), std::string::npos);
    EXPECT_NE(loadError(writeScene(dir, "array.gltf", "[]")).find("not a glTF or GLB file"), std::string::npos);
    EXPECT_NE(loadError(writeScene(dir, "empty.gltf", "")).find("not a glTF or GLB file (it is an empty file)"), std::string::npos);
}

}  // namespace
}  // namespace luz
