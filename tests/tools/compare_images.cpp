// Prints an EXR's error against a reference EXR (app/metrics/image_error.h), for the measurements
// in docs/cad_assemblies.md:
//
//     build/tests/compare_images IMAGE.exr REFERENCE.exr [REFERENCE.stderr.exr]
#include <cstdio>
#include <exception>

#include "metrics/image_error.h"
#include "render/exr_io.h"

int main(int argc, char** argv) {
    if (argc != 3 && argc != 4) {
        std::fprintf(stderr, "usage: compare_images IMAGE.exr REFERENCE.exr [REFERENCE.stderr.exr]\n");
        return 2;
    }
    try {
        const luz::ImageRGB image = luz::readExr(argv[1]), reference = luz::readExr(argv[2]);
        luz::ImageRGB se;
        if (argc == 4) se = luz::readExr(argv[3]);
        const luz::ImageError e = luz::compareImages(image, reference, argc == 4 ? &se : nullptr);
        std::printf("pixels %zu (emitter pixels left out %zu)\nmean ratio %.4f\nmean relative error %.4f\n"
                    "relative rmse %.4f\n",
                    e.pixels, e.emitterPixels, e.meanRatio, e.meanRelativeError, e.relativeRmse);
        if (argc == 4)
            std::printf("reference noise: mre %.4f, relative rmse %.4f; noise-corrected relative rmse %.4f\n",
                        e.referenceNoiseMre, e.referenceNoiseRmse / e.referenceMean, e.relativeNoiseCorrectedRmse);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "compare_images: %s\n", e.what());
        return 1;
    }
    return 0;
}
