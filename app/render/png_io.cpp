// PNG output through stb_image_write.
#include "render/png_io.h"

#include <stdexcept>

#include <stb_image_write.h>

#include "render/atomic_file.h"

namespace luz {

void writePng(const std::filesystem::path& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb8) {
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        if (!stbi_write_png(tmp.c_str(), int(width), int(height), 3, rgb8.data(), int(width * 3)))
            throw std::runtime_error("PNG encoder failed");
    });
}

}  // namespace luz
