// Lets one header be read as C++ and as GLSL (after nvpro-samples' host_device.h): in C++ the
// GLSL vector types alias glm, and LUZ_FN marks functions inline.
#ifndef LUZ_SHARED_LANG_H
#define LUZ_SHARED_LANG_H

#ifdef __cplusplus
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
namespace luz::shared {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec2 = glm::uvec2;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
using uint = uint32_t;
using glm::cross;
using glm::dot;
using glm::normalize;
using glm::abs;
using std::cos;
using std::sin;
}  // namespace luz::shared
#define LUZ_FN inline
#define LUZ_NAMESPACE_BEGIN namespace luz::shared {
#define LUZ_NAMESPACE_END }
#else
#define LUZ_FN
#define LUZ_NAMESPACE_BEGIN
#define LUZ_NAMESPACE_END
#endif

#endif
