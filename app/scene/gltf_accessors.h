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
// Throws luz::Error("accessor N (use): ...") for a missing/sparse accessor or one whose elements
// do not all fit inside its bufferView.
AccessorView accessorView(const tinygltf::Model& model, int index, const std::string& use);

// VEC3 float positions, all finite.
std::vector<glm::vec3> readPositions(const tinygltf::Model& model, int index, const std::string& use);

// SCALAR unsigned byte/short/int indices, each below vertexCount.
std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, uint64_t vertexCount,
                                  const std::string& use);

}  // namespace luz
