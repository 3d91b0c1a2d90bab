// Fly-through camera for luz view: mouse-look (yaw about the camera's up, pitch clamped short of
// it) and WASD/QE motion in the view frame at a speed scaled to the scene (a quarter of its
// bounding diagonal per second of wall time, times 4 with Shift; the seconds each key was held
// come from InputState, so the speed does not depend on the frame rate). Pure logic, no window:
// tests drive it.
#pragma once

#include <array>

#include "scene/scene.h"
#include "view/input/input_state.h"

namespace luz::view {

struct CameraInput {
    std::array<double, 6> held{};  // seconds each Motion key was held this frame (KeyFrame::held)
    bool fast = false;
    double lookDx = 0.0, lookDy = 0.0;  // pixels the mouse moved while looking (+x right, +y down)
};

class CameraController {
public:
    CameraController(const Camera& start, float sceneDiagonal);

    // Jumps to `camera` (a glTF camera or a pose); its up becomes the yaw axis.
    void reset(const Camera& camera);
    // Applies one frame's input. Returns true when the camera moved.
    bool update(const CameraInput& input);

    const Camera& camera() const { return camera_; }
    float speed() const { return speed_; }             // metres per second without Shift
    static constexpr float kRadiansPerPixel = 0.003f;  // mouse-look sensitivity

private:
    Camera camera_;
    float speed_;
};

}  // namespace luz::view
