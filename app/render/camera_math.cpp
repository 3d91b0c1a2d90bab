// Camera matrices for Vulkan.
#include "render/camera_math.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace luz {

glm::mat4 viewFromWorld(const Camera& camera) {
    return glm::lookAtRH(camera.position, camera.position + camera.forward, camera.up);
}

glm::mat4 clipFromView(const Camera& camera, float aspect, float sceneDiagonal) {
    const float znear = camera.znear > 0.0f ? camera.znear : 0.01f;
    float zfar = camera.zfar;
    if (!(zfar > znear)) zfar = std::max(znear * 1000.0f, 4.0f * sceneDiagonal + glm::length(camera.position));
    glm::mat4 p = glm::perspectiveRH_ZO(camera.yfov, aspect, znear, zfar);
    p[1][1] *= -1.0f;
    return p;
}

glm::mat4 clipFromWorld(const Camera& camera, float aspect, float sceneDiagonal) {
    return clipFromView(camera, aspect, sceneDiagonal) * viewFromWorld(camera);
}

Camera defaultCamera(const Bounds& bounds) {
    Camera c;
    c.name = "default";
    const float radius = std::max(0.5f * bounds.diagonal(), 1e-6f);
    c.yfov = glm::radians(45.0f);
    const float distance = radius / std::sin(0.5f * c.yfov);
    c.position = bounds.centre() + glm::vec3(0.0f, 0.0f, distance);
    c.forward = {0.0f, 0.0f, -1.0f};
    c.up = {0.0f, 1.0f, 0.0f};
    c.znear = std::max(distance - radius, distance * 1e-3f) * 0.5f;
    c.zfar = (distance + radius) * 2.0f;
    return c;
}

}  // namespace luz
