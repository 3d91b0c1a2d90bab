// OpenEXR input/output with float32 R, G, B channels.
#include "render/output/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include "core/error.h"
#include "render/output/atomic_file.h"

namespace luz {

void writeExr(const std::filesystem::path& path, const ImageRGB& image) {
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        Imf::Header header(int(image.width), int(image.height));
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        Imf::OutputFile file(tmp.c_str(), header, 1);
        Imf::FrameBuffer frame;
        char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgb.data()));
        const size_t xStride = 3 * sizeof(float), yStride = xStride * image.width;
        frame.insert("R", Imf::Slice(Imf::FLOAT, base, xStride, yStride));
        frame.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xStride, yStride));
        frame.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xStride, yStride));
        file.setFrameBuffer(frame);
        file.writePixels(int(image.height));
    });
}

ImageRGB readExr(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.c_str(), 1);
        const auto window = file.header().dataWindow();
        const int w = window.max.x - window.min.x + 1, h = window.max.y - window.min.y + 1;
        ImageRGB image{uint32_t(w), uint32_t(h)};
        Imf::FrameBuffer frame;
        const size_t xStride = 3 * sizeof(float), yStride = xStride * size_t(w);
        char* base = reinterpret_cast<char*>(image.rgb.data()) -
                     (size_t(window.min.x) * xStride + size_t(window.min.y) * yStride);
        frame.insert("R", Imf::Slice(Imf::FLOAT, base, xStride, yStride));
        frame.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xStride, yStride));
        frame.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xStride, yStride));
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        return image;
    } catch (const std::exception& e) {
        throw Error(path.string() + ": cannot read EXR: " + e.what());
    }
}

}  // namespace luz
