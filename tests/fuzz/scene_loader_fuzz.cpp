// libFuzzer target on the scene loader entry point: every input is written as a scene file (.gltf,
// or .glb when it starts with the GLB magic) into a private folder and loaded. A luz::Error is
// the expected outcome for garbage; anything else (crash, sanitizer report, other exception,
// hang) is a finding. Run with tools/fuzz_loader.sh.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf_loader.h"

namespace {

std::filesystem::path workDir() {
    static const std::filesystem::path dir = [] {
        const char* base = std::getenv("LUZ_FUZZ_DIR");
        auto d = std::filesystem::path(base ? base : "/tmp") / ("luz-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    luz::log::setQuiet(true);
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const auto path = workDir() / (glb ? "scene.glb" : "scene.gltf");
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    luz::LoadLimits limits;
    limits.maxFileBytes = 1u << 24;  // keep each run small
    limits.maxImagePixels = 1u << 20;
    try {
        (void)luz::loadScene(path, limits);
    } catch (const luz::Error&) {
    }
    return 0;
}
