// CPU texture lookups with glTF's sampler rules (wrap modes, nearest or bilinear magnification,
// filtering on linearised sRGB texels), matching the raster pass's fragment stage texel for texel
// (the footprint, wrap and decode functions are shared with GLSL, shaders/shared/texture.h).
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace luz {

// Linear RGB of texture `texture` at uv (already through the TextureRef's transform).
glm::vec3 sampleTexture(const Scene& scene, int texture, glm::vec2 uv);

// The texture's transform applied to a TEXCOORD value.
inline glm::vec2 transformUv(const TextureRef& ref, glm::vec2 uv) { return glm::vec2(ref.uvTransform * glm::vec3(uv, 1.0f)); }

// Mean linear RGB over every texel (the average a patch covering whole periods sees).
glm::vec3 textureMean(const Scene& scene, int texture);

}  // namespace luz
