// PNG/JPEG check and capped decode: magic bytes, header dimensions against the limits, stb_image.
#include "scene/image_decode.h"

#include <climits>
#include <cstring>
#include <memory>

#include <stb_image.h>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

constexpr uint8_t kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

uint32_t bigEndian32(const uint8_t* p) {
    return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

const char* formatName(ImageFormat format) { return format == ImageFormat::png ? "PNG" : "JPEG"; }

const char* stbReason() {
    const char* reason = stbi_failure_reason();
    return reason ? reason : "unknown reason";
}

}  // namespace

ImageInfo checkImage(std::span<const uint8_t> bytes, const LoadLimits& limits) {
    ImageInfo info;
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
        info.format = ImageFormat::png;
    } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
        info.format = ImageFormat::jpeg;
    } else {
        throw Error("not a PNG or JPEG");
    }
    if (bytes.size() > size_t(INT_MAX)) throw Error(strf("%zu bytes is too large to decode", bytes.size()));

    if (info.format == ImageFormat::png) {
        // stb_image refuses very large PNGs in stbi_info without telling their size, so the IHDR
        // chunk (always first, 13 bytes) is read here.
        if (bytes.size() < 8 + 8 + 13) throw Error("corrupt PNG: truncated header");
        if (bigEndian32(bytes.data() + 8) != 13 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
            throw Error("corrupt PNG: the first chunk is not IHDR");
        info.width = bigEndian32(bytes.data() + 16);
        info.height = bigEndian32(bytes.data() + 20);
    } else {
        int w = 0, h = 0, comp = 0;
        if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &comp))
            throw Error(strf("corrupt JPEG: %s", stbReason()));
        info.width = uint32_t(w);
        info.height = uint32_t(h);
    }

    if (info.width == 0 || info.height == 0)
        throw Error(strf("corrupt %s: %u x %u pixels", formatName(info.format), info.width, info.height));
    if (info.width > limits.maxImageSide || info.height > limits.maxImageSide)
        throw Error(strf("%u x %u exceeds the limit of %u pixels a side", info.width, info.height,
                         limits.maxImageSide));
    const uint64_t pixels = uint64_t(info.width) * uint64_t(info.height);
    if (pixels > limits.maxImagePixels)
        throw Error(strf("%u x %u exceeds the limit of %llu pixels", info.width, info.height,
                         (unsigned long long)limits.maxImagePixels));
    return info;
}

DecodedImage decodeImage(std::span<const uint8_t> bytes, const LoadLimits& limits) {
    const ImageInfo info = checkImage(bytes, limits);
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &comp))
        throw Error(strf("corrupt %s: %s", formatName(info.format), stbReason()));
    if (uint32_t(w) != info.width || uint32_t(h) != info.height)
        throw Error(strf("corrupt %s: header size disagrees", formatName(info.format)));
    std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &comp, 4), stbi_image_free);
    if (!pixels) throw Error(strf("cannot decode %s (stb_image: %s)", formatName(info.format), stbReason()));
    if (uint32_t(w) != info.width || uint32_t(h) != info.height)
        throw Error(strf("corrupt %s: decoded size disagrees with the header", formatName(info.format)));
    DecodedImage image;
    image.width = info.width;
    image.height = info.height;
    const size_t size = size_t(info.width) * info.height * 4;
    image.rgba.assign(pixels.get(), pixels.get() + size);
    return image;
}

}  // namespace luz
