// Real key taps through X and GLFW into luz view's window layer: opens a view::Window under the
// X server of DISPLAY (Xvfb in view_window_test), sends each tap as XTest key events (the X
// server's synthetic input, what a keyboard produces) pressed and released within the same
// frame, polls as the frame loop does and counts the presses the window's key queue reports.
// Prints "taps sent N seen M". libX11 and libXtst are opened at run time, so nothing here needs
// the X headers (the window test says what is missing instead).
#include <dlfcn.h>
#include <unistd.h>

#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstring>

#include "core/error.h"
#include "view/window/window.h"

extern "C" void* glfwGetX11Display(void);
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);

namespace {

using KeysymToKeycode = unsigned char (*)(void*, unsigned long);
using Flush = int (*)(void*);
using Sync = int (*)(void*, int);
using WarpPointer = int (*)(void*, unsigned long, unsigned long, int, int, unsigned, unsigned, int, int);
using FakeKey = int (*)(void*, unsigned, int, unsigned long);

template <typename F>
F symbol(void* library, const char* name) {
    void* s = library ? dlsym(library, name) : nullptr;
    if (!s) {
        std::fprintf(stderr, "view_key_probe: %s not found (%s)\n", name, dlerror());
        std::exit(77);
    }
    return reinterpret_cast<F>(s);
}

}  // namespace

int main(int argc, char** argv) {
    const int taps = argc > 1 ? std::atoi(argv[1]) : 10;
    void* x11 = dlopen("libX11.so.6", RTLD_NOW | RTLD_GLOBAL);
    void* xtst = dlopen("libXtst.so.6", RTLD_NOW);
    if (!x11 || !xtst) {
        std::fprintf(stderr, "view_key_probe: cannot open %s (Debian packages libx11-6, libxtst6)\n",
                     !x11 ? "libX11.so.6" : "libXtst.so.6");
        return 77;
    }
    const auto keycodeOf = symbol<KeysymToKeycode>(x11, "XKeysymToKeycode");
    const auto flush = symbol<Flush>(x11, "XFlush");
    const auto sync = symbol<Sync>(x11, "XSync");
    const auto warp = symbol<WarpPointer>(x11, "XWarpPointer");
    const auto fakeKey = symbol<FakeKey>(xtst, "XTestFakeKeyEvent");
    try {
        luz::view::Window window("view_key_probe", 160, 120);
        void* display = glfwGetX11Display();
        // Keyboard focus to the window (no window manager under Xvfb: the pointer and the focus
        // decide where keys go).
        warp(display, 0, glfwGetX11Window(window.handle()), 0, 0, 0, 0, 80, 60);
        glfwFocusWindow(window.handle());
        sync(display, 0);
        for (int k = 0; k < 10; ++k) window.pollEvents(), usleep(10'000);
        (void)window.takeKeys();
        const unsigned p = keycodeOf(display, 0x70);  // XK_p
        int seen = 0;
        for (int t = 0; t < taps; ++t) {
            // A 1 ms tap between two polls: polled key state never sees it.
            fakeKey(display, p, 1, 0);
            flush(display);
            usleep(1'000);
            fakeKey(display, p, 0, 0);
            sync(display, 0);
            usleep(30'000);  // the rest of a frame (and past GLFW's 20 ms key-repeat window)
            window.pollEvents();
            for (int key : window.takeKeys().presses) seen += key == GLFW_KEY_P;
        }
        std::printf("taps sent %d seen %d\n", taps, seen);
        return 0;
    } catch (const luz::Error& e) {
        std::fprintf(stderr, "view_key_probe: %s\n", e.what());
        return 1;
    }
}
