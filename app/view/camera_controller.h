// Fly-through camera for luz view: mouse-look (yaw about the camera's up, pitch clamped short of
// it) and WASD/QE motion in the view frame at a speed scaled to the scene (a quarter of its
// bounding diagonal per second, times 4 with Shift). Pure logic, no window: tests drive it.
#pragma once

#include "scene/scene.h"

namespace luz::view {

struct CameraInput {
    bool forward = false, back = false, left = false, right = false, up = false, down = false;
    bool fast = false;
    double lookDx = 0.0, lookDy = 0.0;  // pixels the mouse moved while looking (+x right, +y down)
};

class CameraController {
public:
    CameraController(const Camera& start, float sceneDiagonal);

    // Jumps to `camera` (a glTF camera or a pose); its up becomes the yaw axis.
    void reset(const Camera& camera);
    // Applies one frame's input over dt seconds. Returns true when the camera moved.
    bool update(const CameraInput& input, double dt);

    const Camera& camera() const { return camera_; }
    float speed() const { return speed_; }             // metres per second without Shift
    static constexpr float kRadiansPerPixel = 0.003f;  // mouse-look sensitivity

private:
    Camera camera_;
    float speed_;
};

}  // namespace luz::view
