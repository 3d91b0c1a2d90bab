// PNG output through stb_image_write.
#include "render/output/png_io.h"

#include <new>
#include <stdexcept>

// stb_image_write instantiated here, static to this file, rather than Debian's libstb copy: its
// encoder assert()s when an allocation fails (stbiw__sbgrowf), which aborts the process with no
// message; here a failed allocation throws, and writePng says what happened. (What the encoder had
// allocated before is not freed on that path; the command ends with the error.)
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_ASSERT(x) ((x) ? (void)0 : throw std::bad_alloc())
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

#include "core/strings.h"
#include "render/output/atomic_file.h"

namespace luz {

void writePng(const std::filesystem::path& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb8) {
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        bool written = false;
        try {
            written = stbi_write_png(tmp.c_str(), int(width), int(height), 3, rgb8.data(), int(width * 3)) != 0;
        } catch (const std::bad_alloc&) {
            throw std::runtime_error(strf("out of memory while encoding the %u x %u PNG", width, height));
        }
        if (!written) throw std::runtime_error("PNG encoder failed");
    });
}

}  // namespace luz
