// Checks that image bytes really are PNG or JPEG with dimensions under the load limits (read from
// the header before any decoding), then decodes them to RGBA8 with stb_image.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "scene/gltf_loader.h"

namespace luz {

enum class ImageFormat { png, jpeg };

struct ImageInfo {
    ImageFormat format = ImageFormat::png;
    uint32_t width = 0;
    uint32_t height = 0;
};

struct DecodedImage {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4 bytes, rows top to bottom
};

// Throws luz::Error("<what is wrong>") (the caller adds "image N: "): not PNG/JPEG, a corrupt
// header, or width/height beyond limits.maxImageSide / limits.maxImagePixels.
ImageInfo checkImage(std::span<const uint8_t> bytes, const LoadLimits& limits);

// checkImage, then a full decode; throws luz::Error on corrupt data.
DecodedImage decodeImage(std::span<const uint8_t> bytes, const LoadLimits& limits);

}  // namespace luz
