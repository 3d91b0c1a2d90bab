// Camera matrices for Vulkan: right-handed view, perspective with depth in [0, 1], y flipped so
// counter-clockwise front faces stay counter-clockwise on screen.
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace luz {

glm::mat4 viewFromWorld(const Camera& camera);
// aspect = width / height of the image; far plane from the camera, else from sceneDiagonal.
glm::mat4 clipFromView(const Camera& camera, float aspect, float sceneDiagonal);
glm::mat4 clipFromWorld(const Camera& camera, float aspect, float sceneDiagonal);

// The documented default view for scenes without a camera: on the +Z side of the bounds' centre,
// looking down -Z, far enough that the bounding sphere fits a 45 degree vertical field of view.
Camera defaultCamera(const Bounds& bounds);

}  // namespace luz
