// Prints an EXR's error against a reference EXR (app/metrics/image_error.h), for the measurements
// in docs/cad_assemblies.md and docs/direct_pixel.md:
//
//     build/tests/compare_images IMAGE.exr REFERENCE.exr [REFERENCE.stderr.exr] [--scene SCENE.gltf]
//                                [--error-png ERROR.png]
//
// --scene: leave out the pixels any part of which sees an emitter, found as the anchor test finds
// them (pathtrace/path_tracer.h's emitterPixels through the scene's first camera).
// --error-png: each pixel's relative error sum_c |x - r| / sum_c r as grey, 0 black to 20 % white
// (left-out pixels blue), for docs/direct_pixel.md.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli/scene_camera.h"
#include "metrics/image_error.h"
#include "pathtrace/path_tracer.h"
#include "render/exr_io.h"
#include "render/png_io.h"
#include "scene/gltf_loader.h"

int main(int argc, char** argv) {
    std::vector<std::string> files;
    std::string scene, errorPng;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--scene" && i + 1 < argc) scene = argv[++i];
        else if (a == "--error-png" && i + 1 < argc) errorPng = argv[++i];
        else files.push_back(a);
    }
    if (files.size() != 2 && files.size() != 3) {
        std::fprintf(stderr, "usage: compare_images IMAGE.exr REFERENCE.exr [REFERENCE.stderr.exr] [--scene SCENE.gltf]\n");
        return 2;
    }
    try {
        luz::ImageRGB image = luz::readExr(files[0]), reference = luz::readExr(files[1]);
        if (!scene.empty()) {
            const luz::Scene s = luz::loadScene(scene);
            reference.emitterMask = luz::emitterPixels(s, luz::chooseCamera(s, ""), reference.width, reference.height);
        }
        if (!errorPng.empty() && image.width == reference.width && image.height == reference.height) {
            std::vector<uint8_t> rgb(size_t(image.width) * image.height * 3);
            for (size_t p = 0; p < size_t(image.width) * image.height; ++p) {
                double d = 0.0, r = 0.0;
                for (int c = 0; c < 3; ++c) d += std::fabs(image.rgb[3 * p + c] - reference.rgb[3 * p + c]), r += reference.rgb[3 * p + c];
                const uint8_t g = uint8_t(std::min(255.0, 255.0 * (r > 0.0 ? d / r : 0.0) / 0.2));
                const bool left = !reference.emitterMask.empty() && reference.emitterMask[p];
                rgb[3 * p] = left ? 0 : g, rgb[3 * p + 1] = left ? 0 : g, rgb[3 * p + 2] = left ? 255 : g;
            }
            luz::writePng(errorPng, image.width, image.height, rgb);
        }
        luz::ImageRGB se;
        if (files.size() == 3) se = luz::readExr(files[2]);
        const luz::ImageError e = luz::compareImages(image, reference, files.size() == 3 ? &se : nullptr);
        std::printf("pixels %zu (emitter pixels left out %zu)\nmean ratio %.4f\nmean relative error %.4f\n"
                    "relative rmse %.4f\n",
                    e.pixels, e.emitterPixels, e.meanRatio, e.meanRelativeError, e.relativeRmse);
        if (files.size() == 3)
            std::printf("reference noise: mre %.4f, relative rmse %.4f; noise-corrected relative rmse %.4f\n",
                        e.referenceNoiseMre, e.referenceNoiseRmse / e.referenceMean, e.relativeNoiseCorrectedRmse);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "compare_images: %s\n", e.what());
        return 1;
    }
    return 0;
}
