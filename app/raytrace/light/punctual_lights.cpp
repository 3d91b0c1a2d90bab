// KHR_lights_punctual lights packed for the shared light functions.
#include "raytrace/light/punctual_lights.h"

#include <algorithm>
#include <cmath>

namespace luz {

shared::PunctualLightData punctualLightData(const PunctualLight& light) {
    shared::PunctualLightData d{};
    const float type = light.type == LightType::point  ? shared::kLightPoint
                       : light.type == LightType::spot ? shared::kLightSpot
                                                       : shared::kLightDirectional;
    d.positionType = glm::vec4(light.position, type);
    d.directionRange = glm::vec4(glm::normalize(light.direction), light.range);
    d.intensity = glm::vec4(light.intensity, 0.0f);
    const float cosOuter = std::cos(light.outerConeAngle), cosInner = std::cos(light.innerConeAngle);
    d.cone = glm::vec4(cosOuter, 1.0f / std::max(1e-3f, cosInner - cosOuter), 0.0f, 0.0f);
    return d;
}

std::vector<shared::PunctualLightData> punctualLightData(std::span<const PunctualLight> lights) {
    std::vector<shared::PunctualLightData> out;
    out.reserve(lights.size());
    for (const PunctualLight& l : lights) out.push_back(punctualLightData(l));
    return out;
}

}  // namespace luz
