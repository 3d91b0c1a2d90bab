// Fly-through camera (see camera_controller.h).
#include "view/input/camera_controller.h"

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

bool CameraController::update(const CameraInput& in) {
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
    // Each key moves along its axis for the time it was held. Keys held together move along the
    // normalised sum at the same speed (a diagonal is not faster), for the longest of their times.
    const glm::vec3 right = glm::normalize(glm::cross(camera_.forward, up));
    const glm::vec3 axes[6] = {camera_.forward, -camera_.forward, -right, right, up, -up};
    glm::vec3 sum(0.0f);
    double longest = 0.0;
    for (size_t m = 0; m < 6; ++m) {
        sum += axes[m] * float(in.held[m]);
        longest = std::max(longest, in.held[m]);
    }
    if (glm::length(sum) > 0.0f && longest > 0.0) {
        camera_.position += glm::normalize(sum) * speed_ * (in.fast ? 4.0f : 1.0f) * float(longest);
        moved = true;
    }
    return moved;
}

}  // namespace luz::view
