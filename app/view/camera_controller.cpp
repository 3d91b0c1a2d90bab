// Fly-through camera (see camera_controller.h).
#include "view/camera_controller.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace luz::view {

CameraController::CameraController(const Camera& start, float sceneDiagonal)
    : camera_(start), speed_(0.25f * std::max(sceneDiagonal, 1e-6f)) {
    reset(start);
}

void CameraController::reset(const Camera& camera) {
    camera_ = camera;
    camera_.forward = glm::normalize(camera.forward);
    camera_.up = glm::normalize(camera.up);
}

bool CameraController::update(const CameraInput& in, double dt) {
    bool moved = false;
    const glm::vec3 up = camera_.up;
    if (in.lookDx != 0.0 || in.lookDy != 0.0) {
        // Yaw about up; pitch about the right axis, kept within 89 degrees of the horizon so the
        // view never flips over the up axis.
        glm::vec3 f = glm::vec3(glm::rotate(glm::mat4(1.0f), float(-in.lookDx) * kRadiansPerPixel, up) * glm::vec4(camera_.forward, 0.0f));
        const float elevation = std::asin(std::clamp(glm::dot(f, up), -1.0f, 1.0f));
        const float limit = glm::radians(89.0f);
        const float pitch = std::clamp(elevation - float(in.lookDy) * kRadiansPerPixel, -limit, limit) - elevation;
        const glm::vec3 right = glm::normalize(glm::cross(f, up));
        f = glm::vec3(glm::rotate(glm::mat4(1.0f), pitch, right) * glm::vec4(f, 0.0f));
        camera_.forward = glm::normalize(f);
        moved = true;
    }
    const glm::vec3 right = glm::normalize(glm::cross(camera_.forward, up));
    glm::vec3 direction(0.0f);
    if (in.forward) direction += camera_.forward;
    if (in.back) direction -= camera_.forward;
    if (in.right) direction += right;
    if (in.left) direction -= right;
    if (in.up) direction += up;
    if (in.down) direction -= up;
    if (glm::length(direction) > 0.0f && dt > 0.0) {
        camera_.position += glm::normalize(direction) * speed_ * (in.fast ? 4.0f : 1.0f) * float(dt);
        moved = true;
    }
    return moved;
}

}  // namespace luz::view
