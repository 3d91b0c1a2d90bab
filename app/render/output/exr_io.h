// OpenEXR input/output: RGB float32 (channels R, G, B), linear radiance, no exposure applied.
#pragma once

#include <filesystem>

#include "render/image.h"

namespace luz {

// Writes `path` through a temporary file in the same directory and a rename, so a failed run
// leaves no partial file and never replaces a good one. Throws luz::Error naming the file.
void writeExr(const std::filesystem::path& path, const ImageRGB& image);
ImageRGB readExr(const std::filesystem::path& path);

}  // namespace luz
