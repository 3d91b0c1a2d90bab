// The loader's recentring (Scene::worldOrigin, gltf_loader.cpp) is invisible to users: a scene
// moved 1e4 m from the origin loads to the same geometry, bounds and cameras in the file's
// coordinates, --eye/--look-at are read in the file's coordinates and `luz view` writes them there;
// a scene near the origin is not moved at all (its coordinates stay exactly as in the file).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/camera_choice.h"
#include "cli/options.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

const glm::dvec3 kOffset(1e4 + 0.123, 1e4 - 0.321, 1e4 + 0.0457);

// The Cornell box under one more root node translated by kOffset.
Scene farCornellBox() {
    std::ifstream in(test::scenePath("cornell_box.gltf"));
    nlohmann::json j = nlohmann::json::parse(in);
    j["nodes"].push_back({{"name", "far"},
                          {"translation", {kOffset.x, kOffset.y, kOffset.z}},
                          {"children", j["scenes"][0]["nodes"]}});
    j["scenes"][0]["nodes"] = nlohmann::json::array({j["nodes"].size() - 1});
    // cornell_box.gltf embeds its buffers (data URIs), so the copy may live anywhere.
    const auto file = test::scratchDir("recentring") / "far_cornell.gltf";
    test::writeFile(file, j.dump());
    return loadScene(file);
}

RenderOptions parse(const std::string& line) {
    std::vector<std::string> words{"luz", "render"};
    std::istringstream ss(line);
    for (std::string w; ss >> w;) words.push_back(w);
    std::vector<const char*> argv;
    for (const auto& w : words) argv.push_back(w.c_str());
    return parseCommandLine(int(argv.size()), argv.data());
}

// Float32 at 1e4 m resolves 1 mm; relative to the working origin the positions keep ~1e-7 m of
// the box's 0.5 m scale, so the file's coordinates come back to 1e-5 m (the composition is in
// double, only the final relative coordinate is rounded).
constexpr double kFarTolerance = 1e-5;

TEST(Recentring, NearSceneIsNotMoved) {
    const Scene near = loadScene(test::scenePath("cornell_box.gltf"));
    EXPECT_EQ(near.worldOrigin, glm::dvec3(0.0));
}

TEST(Recentring, FarSceneHasTheSameGeometryAndCamerasInFileCoordinates) {
    const Scene near = loadScene(test::scenePath("cornell_box.gltf"));
    const Scene far = farCornellBox();
    ASSERT_GT(glm::length(far.worldOrigin), 1e3) << "the far scene is recentred";
    // Relative coordinates stay within a few sizes of the working origin (float32 keeps ~1e-7 m).
    EXPECT_LT(glm::length(glm::dvec3(far.bounds.max)), 64.0 * double(near.bounds.diagonal()));
    ASSERT_EQ(far.meshes.size(), near.meshes.size());
    for (size_t m = 0; m < near.meshes.size(); ++m) {
        ASSERT_EQ(far.meshes[m].positions.size(), near.meshes[m].positions.size());
        for (size_t v = 0; v < near.meshes[m].positions.size(); ++v) {
            const glm::dvec3 file = glm::dvec3(far.meshes[m].positions[v]) + far.worldOrigin;
            const glm::dvec3 expected = glm::dvec3(near.meshes[m].positions[v]) + kOffset;
            ASSERT_LT(glm::length(file - expected), kFarTolerance) << "mesh " << m << " vertex " << v;
        }
    }
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(double(far.bounds.min[k]) + far.worldOrigin[k], double(near.bounds.min[k]) + kOffset[k], kFarTolerance);
        EXPECT_NEAR(double(far.bounds.max[k]) + far.worldOrigin[k], double(near.bounds.max[k]) + kOffset[k], kFarTolerance);
    }
    ASSERT_EQ(far.cameras.size(), near.cameras.size());
    ASSERT_FALSE(near.cameras.empty());
    for (size_t c = 0; c < near.cameras.size(); ++c) {
        const glm::dvec3 file = glm::dvec3(far.cameras[c].position) + far.worldOrigin;
        EXPECT_LT(glm::length(file - (glm::dvec3(near.cameras[c].position) + kOffset)), kFarTolerance);
        EXPECT_LT(glm::length(far.cameras[c].forward - near.cameras[c].forward), 1e-6f);
    }
}

// --eye and --look-at name points in the file; the camera printed by `luz view` is written there
// too, and parsed back it is the same camera.
TEST(Recentring, CameraOptionsAreInFileCoordinates) {
    const Scene near = loadScene(test::scenePath("cornell_box.gltf"));
    const Scene far = farCornellBox();
    const glm::dvec3 eye = glm::dvec3(near.cameras[0].position) + kOffset;
    const glm::dvec3 at = eye + glm::dvec3(0.1, -0.2, -1.0);
    char line[512];
    std::snprintf(line, sizeof line, "--eye %.10g,%.10g,%.10g --look-at %.10g,%.10g,%.10g", eye.x, eye.y, eye.z, at.x, at.y,
                  at.z);
    const Camera posed = chooseCamera(far, parse(line));
    // --eye is parsed into float (1 mm at 1e4 m): the tolerance is that rounding.
    EXPECT_LT(glm::length(glm::dvec3(posed.position) + far.worldOrigin - eye), 2e-3) << line;
    EXPECT_LT(glm::length(glm::dvec3(posed.forward) - glm::normalize(at - eye)), 1e-3) << line;

    const std::string printed = cameraArguments(far.cameras[0], far.worldOrigin);
    const Camera parsed = chooseCamera(far, parse(printed));
    EXPECT_LT(glm::length(glm::dvec3(parsed.position) + far.worldOrigin - (glm::dvec3(near.cameras[0].position) + kOffset)),
              2e-3)
        << printed;
    EXPECT_LT(glm::length(parsed.forward - far.cameras[0].forward), 1e-3f) << printed;
    // Near the origin the round trip is exact, as before the recentring existed.
    const Camera same = chooseCamera(near, parse(cameraArguments(near.cameras[0], near.worldOrigin)));
    EXPECT_EQ(same.position, near.cameras[0].position);
}

}  // namespace
}  // namespace luz
