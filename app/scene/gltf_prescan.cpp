#include "scene/gltf_prescan.h"

#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

using ull = unsigned long long;
using nlohmann::json;

const std::set<std::string> kSupportedExtensions = {
    "KHR_materials_emissive_strength", "KHR_materials_transmission", "KHR_materials_ior",
    "KHR_lights_punctual", "KHR_texture_transform", "KHR_mesh_quantization"};

// tinygltf's reading of an integer property (GetInt): any JSON integer, cast to int.
std::optional<int> intOf(const json& object, const char* key) {
    auto it = object.find(key);
    if (it == object.end() || !it->is_number_integer()) return std::nullopt;
    return static_cast<int>(it->get<int64_t>());
}

std::optional<uint64_t> unsignedOf(const json& object, const char* key) {
    auto it = object.find(key);
    if (it == object.end() || !it->is_number_unsigned()) return std::nullopt;
    return it->get<uint64_t>();
}

const json& arrayOf(const json& doc, const char* key) {
    static const json empty = json::array();
    auto it = doc.find(key);
    return it != doc.end() && it->is_array() ? *it : empty;
}

bool isDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

// tinygltf copies "extras" and "extensions" recursively: deep nesting would overflow the stack.
constexpr size_t kMaxJsonDepth = 100;

size_t jsonDepth(const json& doc) {
    size_t deepest = 0;
    std::vector<std::pair<const json*, size_t>> stack{{&doc, 1}};
    while (!stack.empty()) {
        auto [value, depth] = stack.back();
        stack.pop_back();
        deepest = std::max(deepest, depth);
        if (depth > kMaxJsonDepth) break;
        if (value->is_structured())
            for (const json& child : *value) stack.push_back({&child, depth + 1});
    }
    return deepest;
}

// Checks what tinygltf would otherwise trust: required extensions, where every URI points, and that
// image bufferViews lie inside their buffers (tinygltf forms a pointer into the buffer before any
// image callback can check it).
}  // namespace

bool isSupportedGltfExtension(const std::string& name) { return kSupportedExtensions.contains(name); }

void prescanGltf(const json& doc, const ConfinedFolder& folder) {
    if (!doc.is_object()) throw Error("not a glTF file (the JSON root is not an object)");
    if (jsonDepth(doc) > kMaxJsonDepth) throw Error(strf("JSON nests deeper than %zu levels", kMaxJsonDepth));
    auto asset = doc.find("asset");
    if (asset == doc.end() || !asset->is_object()) throw Error("no \"asset\" object (not a glTF 2.0 file)");
    auto version = asset->find("version");
    if (version == asset->end() || !version->is_string() || version->get<std::string>().rfind("2.", 0) != 0)
        throw Error("asset.version is not \"2.x\" (only glTF 2.0 is supported)");

    for (const json& name : arrayOf(doc, "extensionsRequired")) {
        if (!name.is_string()) throw Error("extensionsRequired holds a non-string");
        if (!kSupportedExtensions.contains(name.get<std::string>()))
            throw Error(strf("required extension '%s' is not supported by luz", name.get<std::string>().c_str()));
    }

    auto checkUri = [&](const char* what, size_t index, const json& object) {
        auto it = object.find("uri");
        if (it == object.end() || !it->is_string()) return;
        const std::string uri = it->get<std::string>();
        if (isDataUri(uri)) return;
        std::string why;
        if (!folder.locateUri(percentDecode(uri), &why))
            throw Error(strf("%s %zu: uri '%s' %s", what, index, uri.c_str(), why.c_str()));
    };
    const json& buffers = arrayOf(doc, "buffers");
    const json& views = arrayOf(doc, "bufferViews");
    for (size_t i = 0; i < buffers.size(); ++i)
        if (buffers[i].is_object()) checkUri("buffer", i, buffers[i]);

    const json& images = arrayOf(doc, "images");
    for (size_t i = 0; i < images.size(); ++i) {
        if (!images[i].is_object()) continue;  // tinygltf reports it
        checkUri("image", i, images[i]);
        const auto viewIndex = intOf(images[i], "bufferView");
        if (!viewIndex || *viewIndex < 0 || size_t(*viewIndex) >= views.size() || !views[*viewIndex].is_object())
            continue;  // tinygltf refuses these before touching any bytes
        const json& view = views[*viewIndex];
        const auto bufferIndex = intOf(view, "buffer");
        const auto length = unsignedOf(view, "byteLength");
        const uint64_t offset = unsignedOf(view, "byteOffset").value_or(0);
        if (!bufferIndex || !length || *bufferIndex < 0 || size_t(*bufferIndex) >= buffers.size()) continue;
        // tinygltf makes every loaded buffer exactly byteLength bytes long.
        const uint64_t bufferLength =
            buffers[*bufferIndex].is_object() ? unsignedOf(buffers[*bufferIndex], "byteLength").value_or(0) : 0;
        uint64_t end = 0;
        if (*length == 0 || __builtin_add_overflow(offset, *length, &end) || end > bufferLength)
            throw Error(strf("image %zu: bufferView %d (byteOffset %llu + byteLength %llu) exceeds buffer %d "
                             "(%llu bytes)",
                             i, *viewIndex, ull(offset), ull(*length), *bufferIndex, ull(bufferLength)));
    }
}


}  // namespace luz
