// luz view's keyboard, taken from GLFW's event queue (its key callback), never from the key state
// polled once per frame: a key pressed and released between two frames still counts once, and the
// fly keys are integrated over the wall time they were held, so motion per second is the same at
// 5 fps and at 150 fps. Pure logic with explicit timestamps: the window feeds it, tests drive it.
#pragma once

#include <array>
#include <vector>

namespace luz::view {

// The six fly directions, in the order of MotionSeconds.
enum class Motion { forward, back, left, right, up, down };

struct KeyFrame {
    std::vector<int> presses;           // keys pressed since the last frame, in order (GLFW key codes)
    std::array<double, 6> held{};       // seconds each Motion key was held within this frame
    bool fast = false;                  // Shift held at some time in the frame
    double seconds = 0.0;               // the frame's wall interval, capped at kMaxFrameSeconds
};

class InputState {
public:
    // A frame longer than this (a screenshot written, a swapchain recreated, the debugger) moves
    // the camera as if it took this long: motion follows wall time but never jumps across a room.
    static constexpr double kMaxFrameSeconds = 0.25;

    explicit InputState(double now = 0.0) : frameStart_(now) {}
    // One GLFW key event (GLFW_PRESS / GLFW_RELEASE; repeats are not presses) at `time` seconds.
    void onKey(int key, int action, double time);
    // Focus lost: every held key is released (GLFW sends no release for keys let go elsewhere).
    void releaseAll(double time);
    // What happened since the previous take, the frame ending at `now`.
    KeyFrame take(double now);
    bool down(int key) const;

private:
    struct Held {
        bool down = false;
        double since = 0.0;     // when it went down (or the frame start, whichever is later)
        double seconds = 0.0;   // held time in the current frame before `since`
    };
    static int motionIndex(int key);  // -1: not a fly key
    std::array<Held, 6> motion_{};
    bool shift_ = false, shiftSeen_ = false;
    std::vector<int> presses_;
    std::vector<int> down_;
    double frameStart_;
};

}  // namespace luz::view
