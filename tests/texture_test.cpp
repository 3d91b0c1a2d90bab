// Textured patches (issue 10 item 2): each patch's reflectance and emission are the texture's
// mean over the patch (radiosity/mesh/patch_textures.h), through the loader's texture coordinate sets
// and KHR_texture_transform. Scenes from tests/data/wild (tools/make_wild_scenes.py): a 1 m floor
// with an 8 x 8 checker of sRGB codes 255 and 64 (linear 1 and 0.0513), nearest filtering.
//
// The means are midpoint sums on whole texels here (patch edges on texel edges, two samples per
// texel and axis), so they are exact up to float rounding: tolerance 1e-5.
#include <gtest/gtest.h>

#include <cmath>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

const float kLight = 1.0f;
const float kDark = float(std::pow((64.0 / 255.0 + 0.055) / 1.055, 2.4));  // sRGB 64, linear
const float kFactor = 0.8f;                                                   // baseColorFactor

PatchMesh meshAt(const Scene& scene, float patchSize) {
    MeshingOptions options;
    options.patchSize = patchSize;
    return meshScene(scene, options);
}

// The checker's linear value at floor point (x, z): u = x + 0.5, v = z + 0.5, 8 checks per unit.
float checkAt(const glm::vec3& p) {
    const int i = int(std::floor((p.x + 0.5f) * 8.0f)), j = int(std::floor((p.z + 0.5f) * 8.0f));
    return (i + j) % 2 == 0 ? kLight : kDark;
}

bool onFloor(const Patch& p) { return std::abs(p.centre.y) < 1e-6f; }

TEST(Texture, EachPatchReflectsTheTextureMeanOverIt) {
    const Scene scene = loadScene(test::dataPath("wild/checker_floor.gltf"));
    // One check per patch: each patch reflects its own check.
    const PatchMesh fine = meshAt(scene, 0.125f);
    ASSERT_FALSE(fine.texturing.empty());
    size_t floorPatches = 0;
    for (size_t i = 0; i < fine.size(); ++i) {
        if (!onFloor(fine.patches[i])) continue;
        ++floorPatches;
        EXPECT_TRUE(fine.texturing.textured[i]);
        EXPECT_NEAR(fine.texturing.reflectance[i].r, kFactor * checkAt(fine.patches[i].centre), 1e-5f) << i;
    }
    EXPECT_EQ(floorPatches, 64u);
    // Two by two checks per patch: the mean of two light and two dark texels, and what the solver sees.
    const PatchMesh coarse = meshAt(scene, 0.25f);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, coarse);
    floorPatches = 0;
    for (size_t i = 0; i < coarse.size(); ++i) {
        if (!onFloor(coarse.patches[i])) continue;
        ++floorPatches;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(problem.rho[i][c], kFactor * 0.5 * (kLight + kDark), 1e-5) << i;
    }
    EXPECT_EQ(floorPatches, 16u);
}

TEST(Texture, TransformAndTexcoordSetGiveTheSameMeans) {
    // A 4 x 4 checker on TEXCOORD_1 through KHR_texture_transform (scale 2, offset two checks) is
    // the 8 x 8 checker on TEXCOORD_0; reading TEXCOORD_0 (all zeros) would give one colour.
    const Scene plain = loadScene(test::dataPath("wild/checker_floor.gltf"));
    const Scene moved = loadScene(test::dataPath("wild/checker_transformed.gltf"));
    const PatchMesh a = meshAt(plain, 0.125f), b = meshAt(moved, 0.125f);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a.texturing.reflectance[i].g, b.texturing.reflectance[i].g, 1e-5f) << i;
}

TEST(Texture, EmissiveTextureSetsEachPatchsEmission) {
    const Scene scene = loadScene(test::dataPath("wild/emissive_checker.gltf"));
    const PatchMesh mesh = meshAt(scene, 0.125f);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    for (size_t i = 0; i < mesh.size(); ++i) {
        const float le = checkAt(mesh.patches[i].centre);
        EXPECT_NEAR(mesh.texturing.emittedRadiance[i].b, le, 1e-5f) << i;
        EXPECT_NEAR(problem.emission[i].b, M_PI * le, 1e-4) << i;  // Lambertian: E = pi L_e
        EXPECT_NEAR(mesh.texturing.reflectance[i].b, kFactor * le, 1e-5f) << i;
    }
}

TEST(Texture, UntexturedScenesHaveNoTexturing) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    EXPECT_TRUE(meshAt(scene, 0.1f).texturing.empty());
}

}  // namespace
}  // namespace luz
