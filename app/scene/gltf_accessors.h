// Checked reading of glTF binary data: the GLB container, every bufferView and accessor range checked
// against the bytes really present (64-bit arithmetic with overflow checks) before anything is read.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <tiny_gltf.h>

namespace luz {

// Checks a whole .glb container (magic, version 2, total length == file size, every chunk inside
// the file, JSON first, BIN second) and returns its JSON chunk. Throws luz::Error("GLB: ...").
// tinygltf's own check misses the BIN chunk's 8-byte header, so this runs first.
std::string_view checkGlb(const std::vector<unsigned char>& bytes);

// Throws luz::Error("bufferView N: ...") unless the view lies inside its buffer.
void checkBufferView(const tinygltf::Model& model, int index);

// A range-checked strided view of one accessor's elements.
struct AccessorView {
    const unsigned char* data = nullptr;  // first element
    uint64_t count = 0;
    uint64_t stride = 0;
    uint64_t elementSize = 0;
    const unsigned char* element(uint64_t i) const { return data + i * stride; }
};

// `use` says what the accessor is for, for messages ("POSITION of mesh 0 primitive 1").
// Throws luz::Error("accessor N (use): ...") for a missing accessor, one without a bufferView, or
// one whose elements do not all fit inside its bufferView. Sparse substitutions are not applied
// here (readAccessor applies them).
AccessorView accessorView(const tinygltf::Model& model, int index, const std::string& use);

// Elements an accessor without a bufferView (all zeros, then its sparse values) may have: such an
// accessor costs no file bytes, so its count alone must not decide the allocation.
constexpr uint64_t kMaxZeroAccessorElements = 1ull << 24;

// Every element of an accessor, as glTF 2.0 section 3.6 defines it: integer components of a
// normalized accessor mapped to [0, 1] (unsigned) or [-1, 1] (signed, max(c / (2^(b-1) - 1), -1)),
// other integers as their values; a bufferView-less accessor reads as zeros; sparse substitutions
// (strictly increasing indices, each below count) applied last.
struct AccessorData {
    uint64_t count = 0;
    uint32_t components = 0;     // per element (3 for VEC3)
    std::vector<double> values;  // count * components
    double at(uint64_t element, uint32_t component) const { return values[size_t(element * components + component)]; }
};
AccessorData readAccessor(const tinygltf::Model& model, int index, const std::string& use);

// VEC3 positions, all finite: float, or (KHR_mesh_quantization) byte/short, normalized or not.
std::vector<glm::vec3> readPositions(const tinygltf::Model& model, int index, const std::string& use);

// VEC3 normals: float, or (KHR_mesh_quantization) byte/short normalized. Values as stored, unchecked
// (a zero or non-finite normal is the caller's to handle: luz shades its triangles flat).
std::vector<glm::vec3> readNormals(const tinygltf::Model& model, int index, const std::string& use);

// VEC2 texture coordinates: float, unsigned byte/short normalized (core glTF), or any of
// KHR_mesh_quantization's integer forms.
std::vector<glm::vec2> readTexcoords(const tinygltf::Model& model, int index, const std::string& use);

// SCALAR unsigned byte/short/int indices (not normalized), each below vertexCount.
std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, uint64_t vertexCount,
                                  const std::string& use);

}  // namespace luz
