// luz view's event-driven keyboard (see input_state.h).
#include "view/input/input_state.h"

#include <GLFW/glfw3.h>

#include <algorithm>

namespace luz::view {

int InputState::motionIndex(int key) {
    switch (key) {
        case GLFW_KEY_W: return int(Motion::forward);
        case GLFW_KEY_S: return int(Motion::back);
        case GLFW_KEY_A: return int(Motion::left);
        case GLFW_KEY_D: return int(Motion::right);
        case GLFW_KEY_E: return int(Motion::up);
        case GLFW_KEY_Q: return int(Motion::down);
        default: return -1;
    }
}

void InputState::onKey(int key, int action, double time) {
    const bool isShift = key == GLFW_KEY_LEFT_SHIFT || key == GLFW_KEY_RIGHT_SHIFT;
    if (action == GLFW_PRESS) {
        if (std::find(down_.begin(), down_.end(), key) == down_.end()) down_.push_back(key);
        presses_.push_back(key);
        if (isShift) shift_ = shiftSeen_ = true;
        if (const int m = motionIndex(key); m >= 0 && !motion_[size_t(m)].down)
            motion_[size_t(m)].down = true, motion_[size_t(m)].since = std::max(time, frameStart_);
    } else if (action == GLFW_RELEASE) {
        down_.erase(std::remove(down_.begin(), down_.end(), key), down_.end());
        if (isShift)
            shift_ = std::find(down_.begin(), down_.end(), GLFW_KEY_LEFT_SHIFT) != down_.end() ||
                     std::find(down_.begin(), down_.end(), GLFW_KEY_RIGHT_SHIFT) != down_.end();
        if (const int m = motionIndex(key); m >= 0 && motion_[size_t(m)].down) {
            Held& h = motion_[size_t(m)];
            h.seconds += std::max(0.0, time - h.since);
            h.down = false;
        }
    }
}

void InputState::releaseAll(double time) {
    for (int key : std::vector<int>(down_)) onKey(key, GLFW_RELEASE, time);
}

KeyFrame InputState::take(double now) {
    KeyFrame f;
    const double interval = std::max(0.0, now - frameStart_);
    const double scale = interval > kMaxFrameSeconds ? kMaxFrameSeconds / interval : 1.0;
    f.seconds = interval * scale;
    for (size_t m = 0; m < motion_.size(); ++m) {
        Held& h = motion_[m];
        double held = h.seconds;
        if (h.down) held += std::max(0.0, now - h.since), h.since = now;
        f.held[m] = std::min(held, interval) * scale;
        h.seconds = 0.0;
    }
    f.fast = shift_ || shiftSeen_;
    shiftSeen_ = shift_;
    f.presses = std::move(presses_);
    presses_.clear();
    frameStart_ = now;
    return f;
}

bool InputState::down(int key) const { return std::find(down_.begin(), down_.end(), key) != down_.end(); }

}  // namespace luz::view
