// Checked binary reading: the GLB container, bufferViews inside buffers, accessors inside views, typed reads.
#include "scene/gltf_accessors.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

using ull = unsigned long long;

uint64_t componentSize(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_INT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
        default: return 0;
    }
}

uint64_t componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4:
        case TINYGLTF_TYPE_MAT2: return 4;
        case TINYGLTF_TYPE_MAT3: return 9;
        case TINYGLTF_TYPE_MAT4: return 16;
        default: return 0;
    }
}

const char* typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        case TINYGLTF_TYPE_MAT2: return "MAT2";
        case TINYGLTF_TYPE_MAT3: return "MAT3";
        case TINYGLTF_TYPE_MAT4: return "MAT4";
        default: return "unknown type";
    }
}

const char* componentName(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
        case TINYGLTF_COMPONENT_TYPE_INT: return "int";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "double";
        default: return "unknown component type";
    }
}

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t littleEndian32(const unsigned char* p) {
    return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

}  // namespace

std::string_view checkGlb(const std::vector<unsigned char>& bytes) {
    const uint64_t size = bytes.size();
    if (size < 12) throw Error(strf("GLB: file is %llu bytes, shorter than the 12-byte header", ull(size)));
    if (littleEndian32(bytes.data()) != kGlbMagic) throw Error("GLB: bad magic (expected \"glTF\")");
    const uint32_t version = littleEndian32(bytes.data() + 4);
    if (version != 2) throw Error(strf("GLB: version %u is not supported (only 2)", version));
    const uint32_t length = littleEndian32(bytes.data() + 8);
    if (length != size)
        throw Error(strf("GLB: header total length %u does not match the file size %llu", length, ull(size)));
    std::string_view jsonChunk;
    bool haveBin = false;
    uint64_t pos = 12;
    for (int chunk = 0; pos < size; ++chunk) {
        if (size - pos < 8) throw Error(strf("GLB: chunk %d header is truncated at byte %llu", chunk, ull(pos)));
        const uint64_t chunkLength = littleEndian32(bytes.data() + pos);
        const uint32_t type = littleEndian32(bytes.data() + pos + 4);
        if (chunkLength > size - pos - 8)
            throw Error(strf("GLB: chunk %d length %llu exceeds the %llu bytes left in the file", chunk,
                             ull(chunkLength), ull(size - pos - 8)));
        if (chunkLength % 4 != 0)
            throw Error(strf("GLB: chunk %d length %llu is not a multiple of 4", chunk, ull(chunkLength)));
        if (chunk == 0) {
            if (type != kChunkJson) throw Error("GLB: the first chunk is not JSON");
            if (chunkLength == 0) throw Error("GLB: the JSON chunk is empty");
            jsonChunk = std::string_view(reinterpret_cast<const char*>(bytes.data() + pos + 8), chunkLength);
        } else if (type == kChunkJson) {
            throw Error(strf("GLB: chunk %d is a second JSON chunk", chunk));
        } else if (type == kChunkBin) {
            if (haveBin || chunk != 1) throw Error(strf("GLB: chunk %d: the BIN chunk must be the second chunk", chunk));
            haveBin = true;
        } else if (chunk == 1) {
            // tinygltf reads whatever follows the JSON chunk as BIN.
            throw Error(strf("GLB: chunk 1 has unknown type 0x%08x (expected BIN)", type));
        }
        pos += 8 + chunkLength;
    }
    if (jsonChunk.empty()) throw Error("GLB: no JSON chunk");
    return jsonChunk;
}

void checkBufferView(const tinygltf::Model& model, int index) {
    if (index < 0 || size_t(index) >= model.bufferViews.size())
        throw Error(strf("bufferView %d does not exist (the file has %zu)", index, model.bufferViews.size()));
    const tinygltf::BufferView& view = model.bufferViews[size_t(index)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
        throw Error(strf("bufferView %d: buffer %d does not exist (the file has %zu)", index, view.buffer,
                         model.buffers.size()));
    const uint64_t bufferSize = model.buffers[size_t(view.buffer)].data.size();
    uint64_t end = 0;
    if (view.byteLength == 0) throw Error(strf("bufferView %d: byteLength is 0", index));
    if (__builtin_add_overflow(uint64_t(view.byteOffset), uint64_t(view.byteLength), &end) || end > bufferSize)
        throw Error(strf("bufferView %d: byteOffset %llu + byteLength %llu exceeds buffer %d (%llu bytes)", index,
                         ull(view.byteOffset), ull(view.byteLength), view.buffer, ull(bufferSize)));
}

AccessorView accessorView(const tinygltf::Model& model, int index, const std::string& use) {
    if (index < 0 || size_t(index) >= model.accessors.size())
        throw Error(strf("accessor %d (%s) does not exist (the file has %zu)", index, use.c_str(),
                         model.accessors.size()));
    const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
    const char* u = use.c_str();
    if (accessor.bufferView < 0) throw Error(strf("accessor %d (%s): no bufferView", index, u));
    checkBufferView(model, accessor.bufferView);
    const tinygltf::BufferView& view = model.bufferViews[size_t(accessor.bufferView)];

    AccessorView out;
    out.elementSize = componentSize(accessor.componentType) * componentCount(accessor.type);
    if (out.elementSize == 0)
        throw Error(strf("accessor %d (%s): unknown componentType %d or type %d", index, u,
                         accessor.componentType, accessor.type));
    out.count = accessor.count;
    if (out.count == 0) throw Error(strf("accessor %d (%s): count is 0", index, u));
    out.stride = view.byteStride ? uint64_t(view.byteStride) : out.elementSize;
    if (out.stride < out.elementSize)
        throw Error(strf("accessor %d (%s): bufferView %d byteStride %llu is smaller than one element (%llu bytes)",
                         index, u, accessor.bufferView, ull(out.stride), ull(out.elementSize)));

    // byteOffset + (count - 1) * stride + elementSize <= byteLength, without overflow.
    uint64_t span = 0, end = 0;
    const bool overflow = __builtin_mul_overflow(out.count - 1, out.stride, &span) ||
                          __builtin_add_overflow(span, out.elementSize, &span) ||
                          __builtin_add_overflow(span, uint64_t(accessor.byteOffset), &end);
    if (overflow || end > uint64_t(view.byteLength))
        throw Error(strf("accessor %d (%s): count %llu x stride %llu from byteOffset %llu exceeds bufferView %d "
                         "(%llu bytes)",
                         index, u, ull(out.count), ull(out.stride), ull(accessor.byteOffset), accessor.bufferView,
                         ull(view.byteLength)));
    const auto& buffer = model.buffers[size_t(view.buffer)].data;
    out.data = buffer.data() + view.byteOffset + accessor.byteOffset;  // both checked above
    return out;
}

namespace {

bool isInteger(int componentType) {
    return componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && componentType != TINYGLTF_COMPONENT_TYPE_DOUBLE;
}

// One component at p (little-endian, possibly unaligned), normalized when asked (glTF 2.0 3.11).
double decodeComponent(const unsigned char* p, int componentType, bool normalized) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const double c = double(int8_t(p[0]));
            return normalized ? std::max(c / 127.0, -1.0) : c;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return normalized ? v / 4294967295.0 : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_INT: {
            int32_t v;
            std::memcpy(&v, p, 4);
            return normalized ? std::max(v / 2147483647.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        default: {
            double v;
            std::memcpy(&v, p, 8);
            return v;
        }
    }
}

// A tightly packed run of `count` elements of `elementSize` bytes from byteOffset in a bufferView.
const unsigned char* packedRange(const tinygltf::Model& model, int view, int64_t byteOffset, uint64_t count,
                                 uint64_t elementSize, const std::string& what) {
    checkBufferView(model, view);
    const tinygltf::BufferView& v = model.bufferViews[size_t(view)];
    uint64_t bytes = 0, end = 0;
    if (byteOffset < 0 || __builtin_mul_overflow(count, elementSize, &bytes) ||
        __builtin_add_overflow(bytes, uint64_t(byteOffset), &end) || end > uint64_t(v.byteLength))
        throw Error(strf("%s: %llu x %llu bytes from byteOffset %lld exceed bufferView %d (%llu bytes)", what.c_str(),
                         ull(count), ull(elementSize), (long long)byteOffset, view, ull(v.byteLength)));
    return model.buffers[size_t(v.buffer)].data.data() + v.byteOffset + uint64_t(byteOffset);
}

void applySparse(const tinygltf::Model& model, int index, const std::string& use, AccessorData& out) {
    const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
    const auto& sparse = accessor.sparse;
    const std::string where = strf("accessor %d (%s): sparse", index, use.c_str());
    if (sparse.count < 1 || uint64_t(sparse.count) > out.count)
        throw Error(strf("%s count %d is not in [1, %llu]", where.c_str(), sparse.count, ull(out.count)));
    const int it = sparse.indices.componentType;
    if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        throw Error(strf("%s indices must be unsigned byte/short/int, not %s", where.c_str(), componentName(it)));
    const uint64_t n = uint64_t(sparse.count);
    const uint64_t indexSize = componentSize(it);
    const uint64_t valueSize = componentSize(accessor.componentType);
    const unsigned char* indices =
        packedRange(model, sparse.indices.bufferView, sparse.indices.byteOffset, n, indexSize, where + " indices");
    const unsigned char* values = packedRange(model, sparse.values.bufferView, sparse.values.byteOffset, n,
                                              valueSize * out.components, where + " values");
    uint64_t previous = 0;
    for (uint64_t k = 0; k < n; ++k) {
        const uint64_t target = uint64_t(decodeComponent(indices + k * indexSize, it, false));
        if (target >= out.count || (k > 0 && target <= previous))
            throw Error(strf("%s index %llu at %llu is out of range or not increasing (count %llu)", where.c_str(),
                             ull(target), ull(k), ull(out.count)));
        previous = target;
        for (uint32_t c = 0; c < out.components; ++c)
            out.values[size_t(target * out.components + c)] = decodeComponent(
                values + (k * out.components + c) * valueSize, accessor.componentType, accessor.normalized);
    }
}

}  // namespace

AccessorData readAccessor(const tinygltf::Model& model, int index, const std::string& use) {
    if (index < 0 || size_t(index) >= model.accessors.size())
        throw Error(strf("accessor %d (%s) does not exist (the file has %zu)", index, use.c_str(),
                         model.accessors.size()));
    const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
    const char* u = use.c_str();
    AccessorData out;
    out.components = uint32_t(componentCount(accessor.type));
    const uint64_t size = componentSize(accessor.componentType);
    if (out.components == 0 || size == 0)
        throw Error(strf("accessor %d (%s): unknown componentType %d or type %d", index, u, accessor.componentType,
                         accessor.type));
    if (accessor.normalized && !isInteger(accessor.componentType))
        throw Error(strf("accessor %d (%s): a %s accessor cannot be normalized", index, u,
                         componentName(accessor.componentType)));
    if (accessor.bufferView >= 0) {
        const AccessorView view = accessorView(model, index, use);
        out.count = view.count;
        out.values.resize(size_t(out.count * out.components));
        for (uint64_t i = 0; i < out.count; ++i)
            for (uint32_t c = 0; c < out.components; ++c)
                out.values[size_t(i * out.components + c)] =
                    decodeComponent(view.element(i) + c * size, accessor.componentType, accessor.normalized);
    } else {
        if (!accessor.sparse.isSparse)
            throw Error(strf("accessor %d (%s): neither a bufferView nor sparse values", index, u));
        out.count = accessor.count;
        if (out.count == 0 || out.count > kMaxZeroAccessorElements)
            throw Error(strf("accessor %d (%s): count %llu without a bufferView is not in [1, %llu]", index, u,
                             ull(out.count), ull(kMaxZeroAccessorElements)));
        out.values.assign(size_t(out.count * out.components), 0.0);
    }
    if (accessor.sparse.isSparse) applySparse(model, index, use, out);
    return out;
}

std::vector<glm::vec3> readPositions(const tinygltf::Model& model, int index, const std::string& use) {
    if (index >= 0 && size_t(index) < model.accessors.size()) {
        const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
        const int ct = accessor.componentType;
        if (accessor.type != TINYGLTF_TYPE_VEC3 || ct == TINYGLTF_COMPONENT_TYPE_DOUBLE ||
            ct == TINYGLTF_COMPONENT_TYPE_INT || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            throw Error(strf("accessor %d (%s): must be VEC3 float, not %s %s", index, use.c_str(),
                             typeName(accessor.type), componentName(ct)));
    }
    const AccessorData data = readAccessor(model, index, use);
    std::vector<glm::vec3> positions(size_t(data.count));
    for (uint64_t i = 0; i < data.count; ++i) {
        const glm::dvec3 p(data.at(i, 0), data.at(i, 1), data.at(i, 2));
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error(strf("accessor %d (%s): element %llu is not finite (%g, %g, %g)", index, use.c_str(),
                             ull(i), p.x, p.y, p.z));
        positions[size_t(i)] = glm::vec3(p);
    }
    return positions;
}

std::vector<glm::vec3> readNormals(const tinygltf::Model& model, int index, const std::string& use) {
    if (index >= 0 && size_t(index) < model.accessors.size()) {
        const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
        const int ct = accessor.componentType;
        const bool quantized = (ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_SHORT) && accessor.normalized;
        if (accessor.type != TINYGLTF_TYPE_VEC3 || (ct != TINYGLTF_COMPONENT_TYPE_FLOAT && !quantized))
            throw Error(strf("accessor %d (%s): must be VEC3 float or normalized byte/short, not %s %s", index,
                             use.c_str(), typeName(accessor.type), componentName(ct)));
    }
    const AccessorData data = readAccessor(model, index, use);
    std::vector<glm::vec3> normals(size_t(data.count));
    for (uint64_t i = 0; i < data.count; ++i)
        normals[size_t(i)] = glm::vec3(glm::dvec3(data.at(i, 0), data.at(i, 1), data.at(i, 2)));
    return normals;
}

std::vector<glm::vec2> readTexcoords(const tinygltf::Model& model, int index, const std::string& use) {
    if (index >= 0 && size_t(index) < model.accessors.size()) {
        const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
        const int ct = accessor.componentType;
        if (accessor.type != TINYGLTF_TYPE_VEC2 || ct == TINYGLTF_COMPONENT_TYPE_DOUBLE ||
            ct == TINYGLTF_COMPONENT_TYPE_INT || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            throw Error(strf("accessor %d (%s): must be VEC2 float or normalized byte/short, not %s %s", index,
                             use.c_str(), typeName(accessor.type), componentName(ct)));
    }
    const AccessorData data = readAccessor(model, index, use);
    std::vector<glm::vec2> uv(size_t(data.count));
    for (uint64_t i = 0; i < data.count; ++i) {
        const glm::dvec2 t(data.at(i, 0), data.at(i, 1));
        if (!std::isfinite(t.x) || !std::isfinite(t.y))
            throw Error(strf("accessor %d (%s): element %llu is not finite", index, use.c_str(), ull(i)));
        uv[size_t(i)] = glm::vec2(t);
    }
    return uv;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, uint64_t vertexCount,
                                  const std::string& use) {
    if (index >= 0 && size_t(index) < model.accessors.size()) {
        const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
        const int ct = accessor.componentType;
        if (accessor.type != TINYGLTF_TYPE_SCALAR || accessor.normalized ||
            (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            throw Error(strf("accessor %d (%s): indices must be SCALAR unsigned byte/short/int, not %s%s %s", index,
                             use.c_str(), accessor.normalized ? "normalized " : "", typeName(accessor.type),
                             componentName(ct)));
    }
    const AccessorData data = readAccessor(model, index, use);
    std::vector<uint32_t> indices(size_t(data.count));
    for (uint64_t i = 0; i < data.count; ++i) {
        const double value = data.values[size_t(i)];
        if (!(value < double(vertexCount)))
            throw Error(strf("accessor %d (%s): index %.0f at element %llu is out of range (vertex count %llu)",
                             index, use.c_str(), value, ull(i), ull(vertexCount)));
        indices[size_t(i)] = uint32_t(value);
    }
    return indices;
}

}  // namespace luz
