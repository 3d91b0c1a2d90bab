// Prints an EXR's error against a reference EXR (app/metrics/image_error.h), for the measurements
// in docs/cad_assemblies.md and docs/direct_pixel.md:
//
//     build/tests/compare_images IMAGE.exr REFERENCE.exr [REFERENCE.stderr.exr] [--scene SCENE.gltf]
//                                [--error-png ERROR.png] [--peak X0,Y0,X1,Y1] [--pngs PREFIX]
//                                [--only MASK.exr | --except MASK.exr] [--tiles N]
//
// --scene: leave out the pixels any part of which sees an emitter, found as the anchor test finds
// them (pathtrace/path_tracer.h's emitterPixels through the scene's first camera).
// --error-png: each pixel's relative error sum_c |x - r| / sum_c r as grey, 0 black to 20 % white
// (left-out pixels blue), for docs/direct_pixel.md.
// --peak: the brightest pixel (mean of its channels) of each image within the window of pixels
// x in [X0, X1), y in [Y0, Y1) (row 0 at the top) and their ratio, for the caustic of
// docs/extended_form_factors.md.
// --pngs: PREFIX_image.png and PREFIX_reference.png, both tone-mapped with the reference's
// automatic exposure (render/output/tonemap.h), so the two read alike side by side.
// --tiles N: the ratio of the image's mean to the reference's over each of N x N tiles (row 0 at the
// top), and each tile's reference noise as a relative standard error: where an image is too dark or
// too bright, read above the per-pixel noise of the reference.
// --only / --except: compare only the pixels where MASK (an image of the same size) is above half
// its brightest pixel's mean, or only the others: e.g. the room seen in a mirror against the rest,
// MASK a render of the scene with every material black but the mirror, made emissive
// (docs/extended_form_factors.md).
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
#include "render/output/exr_io.h"
#include "render/output/png_io.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"

int main(int argc, char** argv) {
    std::vector<std::string> files;
    std::string scene, errorPng, peak, window, pngs, only, except;
    unsigned tiles = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--scene" && i + 1 < argc) scene = argv[++i];
        else if (a == "--error-png" && i + 1 < argc) errorPng = argv[++i];
        else if (a == "--peak" && i + 1 < argc) peak = argv[++i];
        else if (a == "--window" && i + 1 < argc) window = argv[++i];
        else if (a == "--pngs" && i + 1 < argc) pngs = argv[++i];
        else if (a == "--only" && i + 1 < argc) only = argv[++i];
        else if (a == "--except" && i + 1 < argc) except = argv[++i];
        else if (a == "--tiles" && i + 1 < argc) tiles = unsigned(std::stoul(argv[++i]));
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
        if (!only.empty() || !except.empty()) {
            const luz::ImageRGB mask = luz::readExr(only.empty() ? except : only);
            if (mask.width != reference.width || mask.height != reference.height) {
                std::fprintf(stderr, "compare_images: %s: the mask is not the reference's size\n",
                             (only.empty() ? except : only).c_str());
                return 2;
            }
            const size_t n = size_t(mask.width) * mask.height;
            auto value = [&](size_t p) { return (double(mask.rgb[3 * p]) + mask.rgb[3 * p + 1] + mask.rgb[3 * p + 2]) / 3.0; };
            double brightest = 0.0;
            for (size_t p = 0; p < n; ++p) brightest = std::max(brightest, value(p));
            reference.emitterMask.resize(n, 0);
            size_t kept = 0;
            for (size_t p = 0; p < n; ++p) {
                const bool in = value(p) > 0.5 * brightest;
                const bool keep = only.empty() ? !in : in;  // --only keeps the mask's pixels, --except the others
                if (!keep) reference.emitterMask[p] = 1;
                kept += !reference.emitterMask[p];
            }
            std::printf("mask %s: %zu pixels compared\n", (only.empty() ? except : only).c_str(), kept);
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
        if (!pngs.empty()) {
            const float exposure = luz::autoExposure(reference);
            luz::writePng(pngs + "_image.png", image.width, image.height, luz::toneMapSrgb8(image, exposure));
            luz::writePng(pngs + "_reference.png", reference.width, reference.height, luz::toneMapSrgb8(reference, exposure));
        }
        // X0,Y0,X1,Y1 inside both images, or false (said on stderr).
        auto parseWindow = [&](const char* option, const std::string& text, unsigned& x0, unsigned& y0, unsigned& x1,
                               unsigned& y1) {
            if (std::sscanf(text.c_str(), "%u,%u,%u,%u", &x0, &y0, &x1, &y1) == 4 && x0 < x1 && y0 < y1 &&
                x1 <= image.width && y1 <= image.height && image.width == reference.width && image.height == reference.height)
                return true;
            std::fprintf(stderr, "compare_images: %s %s: not a window X0,Y0,X1,Y1 inside both images\n", option, text.c_str());
            return false;
        };
        if (!window.empty()) {
            // Both images' pixel means (R + G + B) / 3 over a window, row by row: where a feature
            // sits and how it is spread.
            unsigned x0 = 0, y0 = 0, x1 = 0, y1 = 0;
            if (!parseWindow("--window", window, x0, y0, x1, y1)) return 2;
            for (const luz::ImageRGB* im : {&image, &reference}) {
                std::printf("%s, pixels (%u..%u) x (%u..%u):\n", im == &image ? "image" : "reference", x0, x1 - 1, y0, y1 - 1);
                for (unsigned y = y0; y < y1; ++y) {
                    for (unsigned x = x0; x < x1; ++x) {
                        const float* c = &im->rgb[3 * (size_t(y) * im->width + x)];
                        std::printf(" %8.3f", (double(c[0]) + c[1] + c[2]) / 3.0);
                    }
                    std::printf("\n");
                }
            }
        }
        if (!peak.empty()) {
            unsigned x0 = 0, y0 = 0, x1 = 0, y1 = 0;
            if (!parseWindow("--peak", peak, x0, y0, x1, y1)) return 2;
            auto brightest = [&](const luz::ImageRGB& im, unsigned& bx, unsigned& by) {
                double best = -1.0;
                for (unsigned y = y0; y < y1; ++y)
                    for (unsigned x = x0; x < x1; ++x) {
                        const float* c = &im.rgb[3 * (size_t(y) * im.width + x)];
                        const double v = (double(c[0]) + c[1] + c[2]) / 3.0;
                        if (v > best) best = v, bx = x, by = y;
                    }
                return best;
            };
            unsigned ix = 0, iy = 0, rx = 0, ry = 0;
            const double pi = brightest(image, ix, iy), pr = brightest(reference, rx, ry);
            std::printf("peak: image %.4f at (%u, %u), reference %.4f at (%u, %u), ratio %.4f\n", pi, ix, iy, pr, rx, ry,
                        pi / pr);
        }
        luz::ImageRGB se;
        if (files.size() == 3) se = luz::readExr(files[2]);
        if (tiles > 0 && image.width == reference.width && image.height == reference.height) {
            std::printf("tiles (image / reference mean; reference's relative standard error):\n");
            for (unsigned ty = 0; ty < tiles; ++ty) {
                for (unsigned tx = 0; tx < tiles; ++tx) {
                    double a = 0.0, r = 0.0, v = 0.0;
                    for (unsigned y = ty * reference.height / tiles; y < (ty + 1) * reference.height / tiles; ++y)
                        for (unsigned x = tx * reference.width / tiles; x < (tx + 1) * reference.width / tiles; ++x) {
                            const size_t p = size_t(y) * reference.width + x;
                            if (!reference.emitterMask.empty() && reference.emitterMask[p]) continue;
                            for (int c = 0; c < 3; ++c) {
                                a += image.rgb[3 * p + c], r += reference.rgb[3 * p + c];
                                if (!se.rgb.empty()) v += double(se.rgb[3 * p + c]) * se.rgb[3 * p + c];
                            }
                        }
                    std::printf(" %6.3f(%4.1f%%)", r > 0.0 ? a / r : 0.0, r > 0.0 ? 100.0 * std::sqrt(v) / r : 0.0);
                }
                std::printf("\n");
            }
        }
        const luz::ImageError e = luz::compareImages(image, reference, files.size() == 3 ? &se : nullptr);
        std::printf("pixels %zu (emitter pixels left out %zu)\nmean ratio %.4f\nmean relative error %.4f\n"
                    "relative rmse %.4f\n",
                    e.pixels, e.emitterPixels, e.meanRatio, e.meanRelativeError, e.relativeRmse);
        if (files.size() == 3)
            std::printf("reference noise: mre %.4f, relative rmse %.4f; noise-corrected relative rmse %.4f\n",
                        e.referenceNoiseMre, e.referenceNoiseRmse / e.referenceMean, e.relativeNoiseCorrectedRmse);
        // Per channel (a tint carried or lost shows here first), over the same pixels.
        if (image.rgb.size() == reference.rgb.size()) {
            double a[3] = {0, 0, 0}, r[3] = {0, 0, 0};
            for (size_t i = 0; i < image.rgb.size(); ++i) {
                if (!reference.emitterMask.empty() && reference.emitterMask[i / 3]) continue;
                a[i % 3] += image.rgb[i], r[i % 3] += reference.rgb[i];
            }
            std::printf("mean ratio per channel: R %.4f, G %.4f, B %.4f\n", a[0] / r[0], a[1] / r[1], a[2] / r[2]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "compare_images: %s\n", e.what());
        return 1;
    }
    return 0;
}
