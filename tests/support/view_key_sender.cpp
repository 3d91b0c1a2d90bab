// Key taps into a running `luz view`, as a user's keyboard makes them: finds the top-level X window
// whose name starts with a prefix (the viewer's "luz view: <scene>"), gives it the pointer and the
// keyboard focus, and sends each named key as an XTest press and release, a pause after each so
// the window draws frames in between. view_window_test runs it beside luz view under one Xvfb:
// the whole path, X server -> GLFW's key callback -> InputState -> view/input/key_actions -> the viewer.
// Usage: view_key_sender PREFIX KEY... (X keysym names: F12, p, Tab, Escape; "sleep:MS" waits).
// Exit 77 where libX11/libXtst cannot be opened, 1 when no such window shows within 120 s.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using Window = unsigned long;
template <typename F>
F symbol(void* library, const char* name) {
    void* s = library ? dlsym(library, name) : nullptr;
    if (!s) {
        std::fprintf(stderr, "view_key_sender: %s not found (%s)\n", name, dlerror());
        std::exit(77);
    }
    return reinterpret_cast<F>(s);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: view_key_sender PREFIX KEY...\n");
        return 2;
    }
    void* x11 = dlopen("libX11.so.6", RTLD_NOW | RTLD_GLOBAL);
    void* xtst = dlopen("libXtst.so.6", RTLD_NOW);
    if (!x11 || !xtst) {
        std::fprintf(stderr, "view_key_sender: cannot open libX11.so.6 / libXtst.so.6 (libx11-6, libxtst6)\n");
        return 77;
    }
    const auto openDisplay = symbol<void* (*)(const char*)>(x11, "XOpenDisplay");
    const auto rootOf = symbol<Window (*)(void*)>(x11, "XDefaultRootWindow");
    const auto queryTree = symbol<int (*)(void*, Window, Window*, Window*, Window**, unsigned*)>(x11, "XQueryTree");
    const auto fetchName = symbol<int (*)(void*, Window, char**)>(x11, "XFetchName");
    const auto xfree = symbol<int (*)(void*)>(x11, "XFree");
    const auto warp = symbol<int (*)(void*, Window, Window, int, int, unsigned, unsigned, int, int)>(x11, "XWarpPointer");
    const auto setFocus = symbol<int (*)(void*, Window, int, unsigned long)>(x11, "XSetInputFocus");
    const auto keysymOf = symbol<unsigned long (*)(const char*)>(x11, "XStringToKeysym");
    const auto keycodeOf = symbol<unsigned char (*)(void*, unsigned long)>(x11, "XKeysymToKeycode");
    const auto sync = symbol<int (*)(void*, int)>(x11, "XSync");
    const auto fakeKey = symbol<int (*)(void*, unsigned, int, unsigned long)>(xtst, "XTestFakeKeyEvent");

    // A window found before it is mapped makes XSetInputFocus a BadMatch, which Xlib's default
    // handler turns into exit(1): ignore X errors (the keys then go where the pointer is).
    using ErrorHandler = int (*)(void*, void*);
    const auto setErrorHandler = symbol<ErrorHandler (*)(ErrorHandler)>(x11, "XSetErrorHandler");
    setErrorHandler([](void*, void*) { return 0; });
    void* display = openDisplay(nullptr);
    if (!display) {
        std::fprintf(stderr, "view_key_sender: cannot open the X display (DISPLAY)\n");
        return 1;
    }
    const std::string prefix = argv[1];
    Window target = 0;
    for (int wait = 0; wait < 1200 && !target; ++wait) {
        Window root = 0, parent = 0, *children = nullptr;
        unsigned count = 0;
        if (queryTree(display, rootOf(display), &root, &parent, &children, &count)) {
            for (unsigned k = 0; k < count && !target; ++k) {
                char* name = nullptr;
                if (fetchName(display, children[k], &name) && name) {
                    if (std::strncmp(name, prefix.c_str(), prefix.size()) == 0) target = children[k];
                    xfree(name);
                }
            }
            if (children) xfree(children);
        }
        if (!target) usleep(100'000);
    }
    if (!target) {
        std::fprintf(stderr, "view_key_sender: no window named '%s...' within 120 s\n", prefix.c_str());
        return 1;
    }
    usleep(1'500'000);  // the viewer's first frames (its swapchain, the panel)
    warp(display, 0, target, 0, 0, 0, 0, 300, 300);  // the pointer in the view, not over the panel
    setFocus(display, target, 2 /* RevertToParent */, 0 /* CurrentTime */);
    sync(display, 0);
    usleep(300'000);
    int sent = 0;
    for (int a = 2; a < argc; ++a) {
        if (std::strncmp(argv[a], "sleep:", 6) == 0) {
            usleep(useconds_t(std::atoi(argv[a] + 6)) * 1000);
            continue;
        }
        const unsigned code = keycodeOf(display, keysymOf(argv[a]));
        if (!code) {
            std::fprintf(stderr, "view_key_sender: no key for '%s'\n", argv[a]);
            return 2;
        }
        fakeKey(display, code, 1, 0);
        sync(display, 0);
        usleep(5'000);  // a short tap
        fakeKey(display, code, 0, 0);
        sync(display, 0);
        ++sent;
        usleep(700'000);  // frames in between (and what the key asked for: a screenshot written)
    }
    std::printf("view_key_sender: %d key(s) sent to '%s'\n", sent, prefix.c_str());
    return 0;
}
