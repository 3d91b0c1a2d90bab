// Loads a glTF 2.0 scene (.gltf or .glb) into luz's Scene, treating the file as hostile input:
// every range is checked before it is read, URIs resolve only inside the scene's own folder,
// images are checked to really be PNG/JPEG with a capped decoded size.
#pragma once

#include <cstdint>
#include <filesystem>

#include "scene/scene.h"

namespace luz {

struct LoadLimits {
    uint64_t maxFileBytes = 1ull << 30;        // any one file: the scene, a buffer, an image
    uint64_t maxImagePixels = 1ull << 26;      // decoded width * height of one image (64 Mpixel)
    uint32_t maxImageSide = 16384;             // pixels
};

// Throws luz::Error with one line "<file>: <what is wrong>" on any problem. sceneIndex picks one
// of the file's scenes (-1: the file's `scene`, else its first); one the file lacks is a
// luz::UsageError naming how many it has.
Scene loadScene(const std::filesystem::path& file, const LoadLimits& limits = {}, int sceneIndex = -1);

}  // namespace luz
