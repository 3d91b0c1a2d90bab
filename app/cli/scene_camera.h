// The camera a command renders from (--camera by index or name; else the scene's first glTF
// camera, else the documented default view), shared by `luz render` and `luz reference`.
#pragma once

#include <string>

#include "scene/scene.h"

namespace luz {

// Throws UsageError naming the cameras the scene has when `wanted` matches none.
Camera chooseCamera(const Scene& scene, const std::string& wanted);

// The image height: `height` if given, else from the camera's aspect ratio, else `width`.
uint32_t imageHeight(const Camera& camera, uint32_t width, uint32_t height);

}  // namespace luz
