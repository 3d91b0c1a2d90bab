// Lets one header be read as C++ and as GLSL (after nvpro-samples' host_device.h): in C++ the
// GLSL vector types alias glm, and LUZ_FN marks functions inline.
#ifndef LUZ_SHARED_LANG_H
#define LUZ_SHARED_LANG_H

#ifdef __cplusplus
#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
namespace luz::shared {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec2 = glm::uvec2;
using uvec3 = glm::uvec3;
using uvec4 = glm::uvec4;
using ivec3 = glm::ivec3;
using mat4 = glm::mat4;
using uint = uint32_t;
using glm::cross;
using glm::dot;
using glm::normalize;
using glm::abs;
using std::cos;
using std::sin;
using std::sqrt;
using glm::clamp;  // scalars (float, double) and vectors alike
using glm::max;
using glm::min;
inline uint floatBitsToUint(float x) { return std::bit_cast<uint32_t>(x); }
inline float uintBitsToFloat(uint x) { return std::bit_cast<float>(x); }
using std::pow;
using std::floor;
}  // namespace luz::shared
#define LUZ_FN inline
// Output parameters: references in C++, `out` / `inout` in GLSL.
#define LUZ_OUT(T) T&
#define LUZ_INOUT(T) T&
// GLSL `precise` (no fused multiply-add contraction); C++ builds for x86-64 without FMA.
#define LUZ_PRECISE
#define LUZ_NAMESPACE_BEGIN namespace luz::shared {
#define LUZ_NAMESPACE_END }
#else
#define LUZ_FN
#define LUZ_OUT(T) out T
#define LUZ_INOUT(T) inout T
#define LUZ_PRECISE precise
#define LUZ_NAMESPACE_BEGIN
#define LUZ_NAMESPACE_END
#endif

#endif
