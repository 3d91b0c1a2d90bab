// luz view's ray pass on the CPU twin without a window (app/view/rays/host_ray_pass): a moving
// camera shows the radiosity, the frames at rest trace a batch of diffuse pixels each in a dither
// order until every pixel holds luz render's tree bit for bit, and the list a device target is
// given holds exactly what it lacks. No Vulkan: the first hits are cast on the CPU.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "radiosity/mesh/mesher.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "radiosity/solve/problem.h"
#include "raytrace/accel/accel.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/raster/subpixel.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"
#include "view/rays/host_ray_pass.h"

namespace luz {
namespace {

// mirror_glass (a mirror, a glass sphere, diffuse walls, an area light) seen from its first camera
// at w x h, its first hits cast on the CPU as the raster pass's visibility buffer holds them, and a
// trace scene whose radiance is the emission alone (any solution does here).
struct TracedView {
    TraceScene trace;
    Camera camera;
    std::vector<VisibilitySample> visibility;
    uint32_t width = 0, height = 0;
};

TracedView tracedView(uint32_t w, uint32_t h) {
    const Scene scene = loadScene(test::scenePath("mirror_glass.gltf"));
    MeshingOptions m;
    m.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, m);
    const auto B = RadiosityProblem::fromScene(scene, mesh).emission;
    TracedView v{makeTraceScene(scene, mesh, radianceFromRadiosity(vertexRadiosity(mesh, B))), scene.cameras.at(0), {}, w, h};
    const RayCaster caster(v.trace.triangles, Accel::bvh, v.trace.triangleObject);
    v.visibility.resize(size_t(w) * h);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            RayCounters counters;
            const RayHit hit = caster.closestHit(primaryRay(v.camera, w, h, float(x) + 0.5f, float(y) + 0.5f), counters);
            if (hit.triangle != kNoTriangle) v.visibility[size_t(y) * w + x] = {hit.triangle, hit.u, hit.v, 0};
        }
    return v;
}

// The window's tracer: --direct pixel trees with `lightSamples` per pixel and emitter.
TraceOptions directOptions(uint32_t lightSamples) {
    TraceOptions options;
    options.directPixel = true;
    options.lightSamples = lightSamples;
    return options;
}

// The window's CPU ray pass with --direct pixel (issue 18 item 3). A moving camera shows the
// radiosity in every diffuse pixel and the ray trees in the specular ones; at rest, each frame adds
// a batch of diffuse pixels' trees (budget 0: one batch), in dither order, until every pixel holds
// exactly luz render's tree (the same tracer, seeds and first hits: bit for bit); a new view goes
// back to the radiosity until traced again. A marker no radiance takes stands for the Gouraud image.
TEST(HostRayPass, StillFramesFillEveryPixelWithRendersTreeAndAMoveShowsTheRadiosity) {
    const TracedView v = tracedView(64, 48);
    const TraceOptions options = directOptions(4);
    const WhittedTracer tracer(v.trace, options);
    const glm::vec3 marker(-1.0f);
    auto gouraud = [&] {
        ImageRGB image(v.width, v.height);
        for (uint32_t y = 0; y < v.height; ++y)
            for (uint32_t x = 0; x < v.width; ++x) image.set(x, y, marker);
        return image;
    };
    ImageRGB reference = gouraud();
    compositeReflectionsFromVisibility(tracer, reference, v.visibility, v.camera);
    size_t diffuse = 0, specular = 0;
    std::vector<uint8_t> isSpecular(v.visibility.size(), 0);
    for (size_t p = 0; p < v.visibility.size(); ++p) {
        const VisibilitySample& s = v.visibility[p];
        if (!s.hit()) continue;
        isSpecular[p] = v.trace.materials[v.trace.triangleMaterial[s.triangle]].specular();
        ++(isSpecular[p] ? specular : diffuse);
    }
    ASSERT_GT(specular, 50u);
    ASSERT_GT(diffuse, view::HostRayPass::kBatch);  // two frames at least

    view::HostRayPass pass;
    pass.setBudgetMilliseconds(0.0);
    auto shows = [&](const ImageRGB& image, size_t p, glm::vec3 value) { return image.at(uint32_t(p % v.width), uint32_t(p / v.width)) == value; };
    // Moving: the specular trees, the radiosity elsewhere.
    ImageRGB moving = gouraud();
    pass.run(tracer, moving, v.visibility, v.camera, true, false);
    for (size_t p = 0; p < v.visibility.size(); ++p) {
        const glm::vec3 expected = isSpecular[p] ? reference.at(uint32_t(p % v.width), uint32_t(p / v.width)) : marker;
        ASSERT_TRUE(shows(moving, p, expected)) << "pixel " << p;
    }
    // At rest: a batch a frame.
    const size_t frames = (diffuse + view::HostRayPass::kBatch - 1) / view::HostRayPass::kBatch;
    ImageRGB still;
    for (size_t f = 1; f <= frames; ++f) {
        still = gouraud();
        pass.run(tracer, still, v.visibility, v.camera, false, true);
        const size_t traced = std::min(diffuse, f * view::HostRayPass::kBatch);
        EXPECT_DOUBLE_EQ(pass.progress(), double(specular + traced) / double(specular + diffuse)) << "frame " << f;
        size_t shown = 0;
        for (size_t p = 0; p < v.visibility.size(); ++p)
            if (v.visibility[p].hit() && !isSpecular[p] && !shows(still, p, marker)) ++shown;
        EXPECT_EQ(shown, traced) << "frame " << f;
    }
    EXPECT_EQ(still.rgb, reference.rgb);  // every pixel: render's tree, bit for bit
    // The first batch is spread over the image (the dither order): its 1024 pixels take the first
    // 64 ranks of all 12 blocks (768 cells) and more, and every aligned 2 x 2 square holds one of
    // those ranks, so every 2 x 2 square of visible diffuse pixels shows one traced after a move.
    ImageRGB moved = gouraud();
    pass.run(tracer, moved, v.visibility, v.camera, true, true);
    EXPECT_DOUBLE_EQ(pass.progress(), double(specular + view::HostRayPass::kBatch) / double(specular + diffuse));
    size_t squares = 0;
    for (uint32_t y = 0; y + 1 < v.height; y += 2)
        for (uint32_t x = 0; x + 1 < v.width; x += 2) {
            bool allDiffuse = true, traced = false;
            for (uint32_t k = 0; k < 4; ++k) {
                const size_t p = size_t(y + k / 2) * v.width + x + k % 2;
                allDiffuse = allDiffuse && v.visibility[p].hit() && !isSpecular[p];
                traced = traced || !shows(moved, p, marker);
            }
            if (!allDiffuse) continue;
            ++squares;
            EXPECT_TRUE(traced) << "square at " << x << ", " << y;
        }
    EXPECT_GT(squares, 100u);
    // For a target on the device (runList): a new view gives every pixel shown (the specular trees
    // and the first batch), and at rest, with the target holding those, only the next batch; each
    // one render's tree.
    view::HostRayPass listed;
    listed.setBudgetMilliseconds(0.0);
    std::vector<uint32_t> pixels;
    std::vector<glm::vec4> radiance;
    auto matchesReference = [&] {
        for (size_t k = 0; k < pixels.size(); ++k)
            if (glm::vec3(radiance[k]) != reference.at(pixels[k] % v.width, pixels[k] / v.width) || radiance[k].a != 1.0f)
                return false;
        return true;
    };
    listed.runList(tracer, v.visibility, v.width, v.height, v.camera, true, true, false, pixels, radiance);
    EXPECT_EQ(pixels.size(), specular + view::HostRayPass::kBatch);
    EXPECT_TRUE(matchesReference());
    listed.runList(tracer, v.visibility, v.width, v.height, v.camera, false, true, true, pixels, radiance);
    EXPECT_EQ(pixels.size(), std::min(view::HostRayPass::kBatch, diffuse - view::HostRayPass::kBatch));
    EXPECT_TRUE(matchesReference());
    listed.runList(tracer, v.visibility, v.width, v.height, v.camera, false, true, false, pixels, radiance);
    EXPECT_EQ(pixels.size(), specular + std::min(diffuse, 3 * view::HostRayPass::kBatch));  // the target drawn anew
    EXPECT_TRUE(matchesReference());
    // --direct patch (the L toggle): the diffuse pixels stay the radiosity even at rest.
    WhittedTracer patchTracer(v.trace, options);
    patchTracer.setDirectPixel(false);
    ImageRGB patch = gouraud();
    view::HostRayPass patchPass;
    patchPass.run(patchTracer, patch, v.visibility, v.camera, true, true, true);
    for (size_t p = 0; p < v.visibility.size(); ++p)
        if (v.visibility[p].hit() && !isSpecular[p]) ASSERT_TRUE(shows(patch, p, marker)) << "pixel " << p;
}

// luz view's still-camera antialiasing (--spp) traces subpixel sample k of a view as luz render's
// composite does: primary rays through the sample's point, random numbers seeded pixel + k x
// pixels; so the sum of the window's samples is render's image. Sample 2 of 4 here, bit for bit,
// and not sample 0's image (the seed and the ray moved).
TEST(HostRayPass, ASubpixelSampleTracesAsRendersCompositeOfThatSample) {
    const TracedView v = tracedView(32, 24);
    const TraceOptions options = directOptions(2);
    const WhittedTracer tracer(v.trace, options);
    const PixelSample sample = subpixelSamples(4).at(2);
    ImageRGB reference(v.width, v.height), centre(v.width, v.height), image(v.width, v.height);
    compositeReflectionsFromVisibility(tracer, reference, v.visibility, v.camera, sample);
    compositeReflectionsFromVisibility(tracer, centre, v.visibility, v.camera);
    view::HostRayPass pass;
    pass.run(tracer, image, v.visibility, v.camera, true, true, true, sample);
    EXPECT_EQ(image.rgb, reference.rgb);
    EXPECT_NE(image.rgb, centre.rgb);
    std::vector<uint32_t> pixels;
    std::vector<glm::vec4> radiance;
    view::HostRayPass listed;
    listed.setBudgetMilliseconds(1e9);
    listed.runList(tracer, v.visibility, v.width, v.height, v.camera, true, true, false, pixels, radiance, sample);
    ASSERT_FALSE(pixels.empty());
    for (size_t k = 0; k < pixels.size(); ++k)
        ASSERT_EQ(glm::vec3(radiance[k]), reference.at(pixels[k] % v.width, pixels[k] / v.width)) << "pixel " << pixels[k];
}

// The dither order's ranks: each of a 16 x 16 block's cells once, and the first four in four
// different quadrants (coarse to fine).
TEST(HostRayPass, TheDitherOrderVisitsEveryCellOnceCoarseToFine) {
    std::set<uint32_t> ranks;
    std::vector<glm::uvec2> cellOf(256);
    for (uint32_t y = 0; y < 16; ++y)
        for (uint32_t x = 0; x < 16; ++x) {
            const uint32_t r = view::bayerRank(x, y, 4);
            ranks.insert(r);
            if (r < 256) cellOf[r] = {x, y};
        }
    EXPECT_EQ(ranks.size(), 256u);
    EXPECT_EQ(*ranks.rbegin(), 255u);
    std::set<uint32_t> quadrants;
    for (uint32_t r = 0; r < 4; ++r) quadrants.insert(cellOf[r].x / 8 + 2 * (cellOf[r].y / 8));
    EXPECT_EQ(quadrants.size(), 4u);
}

}  // namespace
}  // namespace luz
