// What each key press does in luz view, in one place: the frame loop applies every press from the
// window's key queue (view/input/input_state.h) through applyKeyPress, and the README's key table is
// checked against kKeyBindings (view_logic_test). The fly keys (W A S D E Q, Shift) are not
// presses: InputState integrates the time they are held.
#pragma once

#include <array>
#include <cstddef>

#include "view/window/overlay_panel.h"

namespace luz::view {

struct KeyEffect {
    bool quit = false;
    int camera = -1;  // the glTF camera to jump to (-1: none)
};

// One press. `typing`: Dear ImGui has the keyboard (a slider's value being typed), where only F1
// acts (Tab moves between its fields there, and letters are text).
KeyEffect applyKeyPress(int key, bool typing, size_t cameraCount, PanelControls& controls);

// The keys applyKeyPress acts on, as the README's table names them.
struct KeyBinding {
    const char* readmeName;  // the key's name in the README's window table
    const char* does;
};
extern const std::array<KeyBinding, 8> kKeyBindings;

}  // namespace luz::view
