// KHR_lights_punctual lights in the layout the shared light code reads (shaders/shared/punctual.h),
// so the CPU passes and the GPU tracer evaluate each light with the same functions.
#pragma once

#include <span>
#include <vector>

#include "scene/scene.h"
#include "shared/punctual.h"

namespace luz {

// The extension's falloff parameters precomputed: cos(outer), 1 / max(1e-3, cos(inner) - cos(outer))
// (the README's lightAngleScale), the range window and the type tag.
shared::PunctualLightData punctualLightData(const PunctualLight& light);
std::vector<shared::PunctualLightData> punctualLightData(std::span<const PunctualLight> lights);

// True for lights at a position (point, spot): those get a light buffer.
inline bool positional(const PunctualLight& light) { return light.type != LightType::directional; }

}  // namespace luz
