// Checks on a glTF file's JSON before tinygltf parses it (scene/gltf_loader): what tinygltf would
// otherwise trust (nesting depth, the asset version, required extensions, where every URI points,
// image bufferViews inside their buffers). Each failure is a luz::Error saying what is wrong.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "scene/safe_files.h"

namespace luz {

// An extension luz honours: extensionsRequired may name it; others there are refused, others in
// extensionsUsed are ignored with a warning.
bool isSupportedGltfExtension(const std::string& name);

void prescanGltf(const nlohmann::json& doc, const ConfinedFolder& folder);

}  // namespace luz
