// luz view's key presses (see key_actions.h).
#include "view/input/key_actions.h"

#include <GLFW/glfw3.h>

namespace luz::view {

const std::array<KeyBinding, 8> kKeyBindings{{
    {"1 - 9", "jump to the scene's glTF cameras"},
    {"P", "print the view as a luz render command"},
    {"Space", "pause / resume the solve"},
    {"R", "restart the solve"},
    {"L", "per-pixel direct light on / off (--direct pixel / patch)"},
    {"F12", "screenshot into --screenshot-dir"},
    {"F1 or Tab", "hide / show the panel"},
    {"Esc", "quit"},
}};

KeyEffect applyKeyPress(int key, bool typing, size_t cameraCount, PanelControls& c) {
    KeyEffect effect;
    if (key == GLFW_KEY_F1 || (key == GLFW_KEY_TAB && !typing)) c.visible = !c.visible;
    if (typing) return effect;
    if (key == GLFW_KEY_ESCAPE) effect.quit = true;
    if (key == GLFW_KEY_SPACE) c.paused = !c.paused;
    if (key == GLFW_KEY_R) c.restart = true;
    if (key == GLFW_KEY_L) c.directPixel = !c.directPixel;
    if (key == GLFW_KEY_P) c.printCamera = true;
    if (key == GLFW_KEY_F12) c.screenshot = true;
    if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9 && size_t(key - GLFW_KEY_1) < cameraCount) effect.camera = key - GLFW_KEY_1;
    return effect;
}

}  // namespace luz::view
