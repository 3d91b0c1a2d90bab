// PNG output (8-bit sRGB, through stb_image_write) via a temporary file and a rename.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace luz {

void writePng(const std::filesystem::path& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb8);

}  // namespace luz
