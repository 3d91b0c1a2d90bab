// Punctual lights seen in planar mirrors as part of the radiosity's first shot (issue 19 item 5,
// raytrace/light/specular/mirror_lights.h): a point light's mirror image in a plane mirror lights a patch
// with k_r I cos / d^2, d the distance to the image, through the mirror's polygon only, with both
// legs (light -> mirror, mirror -> patch) shadowed; between two mirrors every image up to the
// depth counts; a room whose floor sees its light only in the
// mirror gets light on the floor (none with the mirror black); and --direct pixel, whose shadow rays
// do not follow mirrors, keeps that light in the radiosity's indirect part: its image agrees with
// --direct patch in mean (nothing counted twice or lost).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/light/direct_light.h"
#include "raytrace/light/indirect_light.h"
#include "raytrace/light/specular/mirror_lights.h"
#include "scene/gltf_loader.h"
#include "support/patch_builder.h"
#include "support/render_run.h"
#include "support/test_support.h"

namespace luz {
namespace {

// A grey diffuse material (0) and a metal mirror (1) with a coloured k_r, per channel.
const glm::vec3 kMirrorKr(0.9f, 0.6f, 0.3f);

Scene mirrorScene(std::vector<PunctualLight> lights) {
    Scene s;
    Material grey;
    grey.name = "grey";
    grey.rho = glm::vec3(0.5f);
    Material mirror;
    mirror.name = "mirror";
    mirror.metallic = 1.0f;
    mirror.roughness = 0.0f;
    mirror.baseColor = kMirrorKr;
    mirror.metalReflectance = kMirrorKr;  // CONVENTIONS.md: k_r = m c for a smooth metal, rho = 0
    s.materials = {grey, mirror};
    s.lights = std::move(lights);
    return s;
}

// A square of side `side` centred at c with unit normal n (one quad patch), material 0.
void square(test::MeshBuilder& b, glm::vec3 c, glm::vec3 n, float side) {
    const glm::vec3 helper = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t1 = glm::normalize(glm::cross(helper, n)), t2 = glm::cross(n, t1);  // t1 x t2 = n
    b.grid(c - 0.5f * side * (t1 + t2), side * t1, side * t2, 1);
}

struct Receiver {
    glm::vec3 centre, normal;
};

// The 4 x 4 m mirror y = 0 facing up (patches [0, 4)), then receivers of 1 cm, then occluders.
struct MirrorFloor {
    test::MeshBuilder b;
    uint32_t firstReceiver = 0;
    explicit MirrorFloor(const std::vector<Receiver>& receivers, const std::vector<Receiver>& occluders = {}) {
        b.grid({-2.0f, 0.0f, 2.0f}, {4.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -4.0f}, 2);  // normal (4,0,0) x (0,0,-4) = +y
        for (Patch& p : b.mesh.patches) p.material = 1;
        firstReceiver = uint32_t(b.mesh.patches.size());
        for (const Receiver& r : receivers) square(b, r.centre, r.normal, 0.01f);
        for (const Receiver& o : occluders) square(b, o.centre, o.normal, 0.2f);
    }
};

TEST(MirrorLights, PointLightAboveAPlaneMirrorGivesItsImagesIrradiance) {
    // A point light of intensity I at h = 1 m over a 4 x 4 m plane mirror (k_r per channel): a small
    // patch at x gets k_r I cos / d^2 through the mirror, d = |x - L'| to the image L' = (0, -h, 0),
    // cos between its normal and x -> L'. Over a 1 cm patch at d > 0.8 m cos / d^2 varies by
    // (side / d)^2 ~ 2e-4 at second order (the first cancels over the symmetric strata), float adds
    // ~1e-6: 1e-3 relative. The patches face down or sideways, so none shadows another's legs.
    const glm::vec3 light(0.0f, 1.0f, 0.0f), I(2.0f, 1.0f, 0.5f), image(0.0f, -1.0f, 0.0f);
    const std::vector<Receiver> receivers = {
        {{0.3f, 0.5f, 0.2f}, {0.0f, -1.0f, 0.0f}},
        {{-0.8f, 0.3f, 0.5f}, glm::normalize(glm::vec3(0.4f, -1.0f, -0.3f))},
        {{1.0f, 0.6f, -1.1f}, glm::normalize(glm::vec3(-1.0f, -0.5f, 0.2f))},
        {{-1.2f, 0.1f, -0.7f}, glm::normalize(glm::vec3(0.2f, -0.3f, 1.0f))},
    };
    MirrorFloor room(receivers);
    PunctualLight bulb;
    bulb.position = light;
    bulb.intensity = I;
    const Scene scene = mirrorScene({bulb});
    const DirectLight direct = computeDirectLight(scene, room.b.mesh);
    ASSERT_EQ(direct.mirrored.size(), room.b.mesh.size());
    EXPECT_EQ(direct.stats.mirrorPlanes, 1u);
    for (size_t k = 0; k < receivers.size(); ++k) {
        const glm::dvec3 x(receivers[k].centre), n(receivers[k].normal);
        const glm::dvec3 toImage = glm::dvec3(image) - x;
        const double d = glm::length(toImage), cosTheta = glm::dot(n, toImage / d);
        ASSERT_GT(cosTheta, 0.1);
        const glm::dvec3 expected = glm::dvec3(kMirrorKr) * glm::dvec3(I) * cosTheta / (d * d);
        const glm::dvec3 got = direct.mirrored[room.firstReceiver + k];
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] / expected[c], 1.0, 1e-3) << "receiver " << k << " channel " << c;
    }
    // The mirror itself gets nothing from its own image (it lies in the plane).
    for (uint32_t p = 0; p < room.firstReceiver; ++p) EXPECT_EQ(direct.mirrored[p], glm::dvec3(0.0));
}

TEST(MirrorLights, BothLegsAreShadowedAndTheMirrorPointMustLieOnTheMirror) {
    // Receivers facing down over the mirror y = 0, light at (0, 1, 0), image (0, -1, 0). Receiver
    // k's mirror point is x_k / (1 + y_k) horizontally (on the line x_k -> image at y = 0).
    const std::vector<Receiver> receivers = {
        {{0.6f, 0.5f, 0.0f}, {0.0f, -1.0f, 0.0f}},    // 0: mirror point (0.4, 0, 0); its light -> mirror leg blocked
        {{-0.6f, 0.5f, 0.0f}, {0.0f, -1.0f, 0.0f}},   // 1: mirror point (-0.4, 0, 0); its mirror -> patch leg blocked
        {{0.0f, 0.5f, 0.9f}, {0.0f, -1.0f, 0.0f}},    // 2: clear
        {{3.3f, 0.1f, 0.0f}, {0.0f, -1.0f, 0.0f}},    // 3: mirror point (3.0, 0, 0), off the 4 x 4 m mirror
        {{0.0f, -0.5f, -0.5f}, {0.0f, 1.0f, 0.0f}},   // 4: under the mirror (its back): no image
    };
    // Occluders (20 cm, facing up): one at the middle of receiver 0's first leg, from (0, 1, 0) to
    // (0.4, 0, 0); one at the middle of receiver 1's second leg, from (-0.4, 0, 0) to (-0.6, 0.5, 0).
    const std::vector<Receiver> occluders = {
        {{0.2f, 0.5f, 0.0f}, {0.0f, 1.0f, 0.0f}},
        {{-0.5f, 0.25f, 0.0f}, {0.0f, 1.0f, 0.0f}},
    };
    PunctualLight bulb;
    bulb.position = {0.0f, 1.0f, 0.0f};
    bulb.intensity = glm::vec3(1.0f);
    const Scene scene = mirrorScene({bulb});
    MirrorFloor open(receivers), shadowed(receivers, occluders);
    const DirectLight clear = computeDirectLight(scene, open.b.mesh);
    const DirectLight blocked = computeDirectLight(scene, shadowed.b.mesh);
    const auto at = [&](const DirectLight& d, const MirrorFloor& f, size_t k) { return d.mirrored[f.firstReceiver + k].x; };
    for (size_t k = 0; k < 3; ++k) EXPECT_GT(at(clear, open, k), 0.1) << k;  // k_r I cos / d^2 ~ 0.9 / 1.5^2
    EXPECT_EQ(at(blocked, shadowed, 0), 0.0) << "light -> mirror leg blocked";
    EXPECT_EQ(at(blocked, shadowed, 1), 0.0) << "mirror -> receiver leg blocked";
    EXPECT_NEAR(at(blocked, shadowed, 2) / at(clear, open, 2), 1.0, 1e-6) << "unshadowed receiver unchanged";
    EXPECT_EQ(at(clear, open, 3), 0.0) << "mirror point off the mirror polygon";
    EXPECT_EQ(at(clear, open, 4), 0.0) << "behind the mirror";
}

TEST(MirrorLights, SpotAndDirectionalImagesKeepTheirConeAndDirection) {
    // A spot aimed straight down: through the mirror a receiver gets the cone factor of the angle at
    // the real light between its axis and the light -> mirror point ray. A directional light
    // shining down with irradiance E: k_r E cos through the mirror, cos with the reflected (upward)
    // direction, at every height.
    const std::vector<Receiver> receivers = {
        {{0.25f, 0.5f, 0.0f}, {0.0f, -1.0f, 0.0f}},
        {{0.4f, 0.3f, 0.3f}, glm::normalize(glm::vec3(0.3f, -1.0f, 0.0f))},
    };
    MirrorFloor room(receivers);
    PunctualLight spot;
    spot.type = LightType::spot;
    spot.position = {0.0f, 1.0f, 0.0f};
    spot.direction = {0.0f, -1.0f, 0.0f};
    spot.intensity = glm::vec3(1.0f);
    spot.innerConeAngle = 0.1f;
    spot.outerConeAngle = 0.5f;
    PunctualLight sun;
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f));
    sun.intensity = glm::vec3(3.0f);
    for (const PunctualLight& l : {spot, sun}) {
        const DirectLight direct = computeDirectLight(mirrorScene({l}), room.b.mesh);
        for (size_t k = 0; k < receivers.size(); ++k) {
            const glm::dvec3 x(receivers[k].centre), n(receivers[k].normal);
            double expected;
            if (l.type == LightType::spot) {
                // u: from the image (0, -1, 0) to x; mirrored, (u.x, -u.y, u.z) is the ray leaving the
                // real light towards the mirror point, at cos = u.y from the axis -y.
                const glm::dvec3 fromImage = x - glm::dvec3(0.0, -1.0, 0.0);
                const double d = glm::length(fromImage);
                const glm::dvec3 u = fromImage / d;
                const double cosOuter = std::cos(0.5), cosInner = std::cos(0.1);
                double cone = std::clamp((u.y - cosOuter) / (cosInner - cosOuter), 0.0, 1.0);
                cone *= cone;
                expected = kMirrorKr.x * cone * glm::dot(n, -u) / (d * d);
            } else {
                // The sunlight reflected travels along r = (s.x, -s.y, s.z): it comes to x from -r.
                const glm::dvec3 sd(sun.direction), r(sd.x, -sd.y, sd.z);
                expected = kMirrorKr.x * 3.0 * glm::dot(n, -r);
            }
            ASSERT_GT(expected, 1e-3) << k;
            EXPECT_NEAR(direct.mirrored[room.firstReceiver + k].x / expected, 1.0, 2e-3)
                << (l.type == LightType::spot ? "spot" : "directional") << " receiver " << k;
        }
    }
}

TEST(MirrorLights, AOneSidedMirrorReflectsFromItsFrontOnlyADoubleSidedOneFromBoth) {
    // Light and receiver under the mirror y = 0, which faces up: a one-sided metal's back absorbs
    // (CONVENTIONS.md), so nothing; a doubleSided one (a twin patch facing down) reflects them with
    // the image (0, 1, 0) above. (The one-sided case is held twice: by the side test and by the
    // first leg's shadow ray, which leaves the mirror point on the front and crosses the mirror.)
    // Planes merged regardless of their normal's sign (one plane for both sides): 0 here, red.
    const glm::vec3 light(0.0f, -1.0f, 0.0f);
    const Receiver under{{0.3f, -0.5f, 0.2f}, {0.0f, 1.0f, 0.0f}};
    PunctualLight bulb;
    bulb.position = light;
    bulb.intensity = glm::vec3(1.0f);
    for (bool doubleSided : {false, true}) {
        Scene scene = mirrorScene({bulb});
        scene.materials[1].doubleSided = doubleSided;
        test::MeshBuilder b;
        b.grid({-2.0f, 0.0f, 2.0f}, {4.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -4.0f}, 2);  // facing up
        if (doubleSided) b.grid({-2.0f, 0.0f, 2.0f}, {0.0f, 0.0f, -4.0f}, {4.0f, 0.0f, 0.0f}, 2);  // its twin, down
        for (Patch& p : b.mesh.patches) p.material = 1;
        const uint32_t receiver = uint32_t(b.mesh.patches.size());
        square(b, under.centre, under.normal, 0.01f);
        const DirectLight direct = computeDirectLight(scene, b.mesh);
        if (!doubleSided) {
            EXPECT_EQ(direct.mirrored[receiver], glm::dvec3(0.0)) << "the back of a one-sided mirror";
            continue;
        }
        const glm::dvec3 toImage = glm::dvec3(0.0, 1.0, 0.0) - glm::dvec3(under.centre);
        const double d = glm::length(toImage);
        const double expected = double(kMirrorKr.x) * (toImage.y / d) / (d * d);
        EXPECT_NEAR(direct.mirrored[receiver].x / expected, 1.0, 1e-3);
        EXPECT_EQ(direct.stats.mirrorPlanes, 2u);  // one plane a side
    }
}

TEST(MirrorLights, BetweenTwoParallelMirrorsEveryImageUpToTheDepthCounts) {
    // Mirrors y = 0 (facing up) and y = 2 (facing down), 40 x 40 m, k_r per channel; a point light
    // at y = 1.5. Its images: y = -1.5 (in the floor mirror, A), 2.5 (B), 5.5 (A then B), -2.5 (B
    // then A), -5.5, 6.5, ... each the product k_r^depth. A 1 cm receiver at (-1, 0.5, 0) facing +x
    // sees them all on the line x = 0 (cos = 1 / d): through n reflections it gets
    // sum over the chains of k_r^n I / d^3, within 1e-3 as above. One reflection: the first two only.
    test::MeshBuilder b;
    b.grid({-20.0f, 0.0f, 20.0f}, {40.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -40.0f}, 1);  // y = 0, up
    b.grid({-20.0f, 2.0f, 20.0f}, {0.0f, 0.0f, -40.0f}, {40.0f, 0.0f, 0.0f}, 1);  // y = 2, down
    for (Patch& p : b.mesh.patches) p.material = 1;
    const uint32_t receiver = uint32_t(b.mesh.patches.size());
    const glm::dvec3 x(-1.0, 0.5, 0.0);
    square(b, glm::vec3(x), {1.0f, 0.0f, 0.0f}, 0.01f);
    PunctualLight bulb;
    bulb.position = {0.0f, 1.5f, 0.0f};
    bulb.intensity = glm::vec3(1.0f);
    const Scene scene = mirrorScene({bulb});
    for (uint32_t bounces : {1u, 2u, 5u}) {
        DirectLightOptions options;
        options.mirrorBounces = bounces;
        const DirectLight direct = computeDirectLight(scene, b.mesh, options);
        EXPECT_EQ(direct.stats.mirrorBounces, bounces);
        glm::dvec3 expected(0.0);
        // Images after n reflections, starting in A (yA) and in B (yB): y -> -y in A, y -> 4 - y in B.
        double yA = 1.5, yB = 1.5;
        for (uint32_t n = 1; n <= bounces; ++n) {
            yA = n % 2 ? -yA : 4.0 - yA;  // A, B, A, ...
            yB = n % 2 ? 4.0 - yB : -yB;  // B, A, B, ...
            for (double y : {yA, yB}) {
                const double d = glm::length(glm::dvec3(0.0, y, 0.0) - x);
                expected += glm::pow(glm::dvec3(kMirrorKr), glm::dvec3(double(n))) / (d * d * d);
            }
        }
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(direct.mirrored[receiver][c] / expected[c], 1.0, 1e-3) << bounces << " bounces, channel " << c;
    }
}

TEST(MirrorLights, MoreMirrorPlanesThanTheCapLeaveTheImagesToTheLightRaysAndSaySo) {
    // Cost is samples x lights x chains: past MirrorLights::kMaxImageChains single reflections a
    // light's images are left out whole (and the stats say so, for the render's warning), rather than
    // a first shot that takes minutes. kMaxImageChains + 4 mirror squares of 1 cm, each its own plane
    // (on a 2 cm grid, each a millimetre below the one before). The light rays (caustic_light.h)
    // then carry that light instead: a 20 cm receiver facing down beside the light gets some, less
    // than a whole mirror at the top square's plane would give it (k_r I cos / d^2 from the image
    // (0.6, -1, 0.6); the squares lie lower and cover a quarter of the grid); with the light rays
    // off, nothing.
    test::MeshBuilder b;
    const uint32_t planes = uint32_t(MirrorLights::kMaxImageChains) + 4;
    for (uint32_t i = 0; i < planes; ++i)
        square(b, {float(i % 64) * 0.02f, -0.001f * float(i), float(i / 64) * 0.02f}, {0.0f, 1.0f, 0.0f}, 0.01f);
    for (Patch& p : b.mesh.patches) p.material = 1;
    const uint32_t receiver = uint32_t(b.mesh.patches.size());
    square(b, {0.9f, 0.5f, 0.6f}, {0.0f, -1.0f, 0.0f}, 0.2f);
    PunctualLight bulb;
    bulb.position = {0.6f, 1.0f, 0.6f};
    DirectLightOptions imagesOnly;
    imagesOnly.caustics.raysPerPatch = 0;
    const DirectLight images = computeDirectLight(mirrorScene({bulb}), b.mesh, imagesOnly);
    EXPECT_EQ(images.stats.mirrorPlanes, planes);
    EXPECT_TRUE(images.stats.mirrorImagesLeftOut);
    EXPECT_EQ(images.stats.mirrorBounces, 0u);
    EXPECT_EQ(images.mirrored[receiver], glm::dvec3(0.0));
    const DirectLight rays = computeDirectLight(mirrorScene({bulb}), b.mesh);
    EXPECT_TRUE(rays.stats.mirrorImagesLeftOut);
    EXPECT_GT(rays.stats.caustics.rays, 0u);
    const glm::dvec3 toImage = glm::dvec3(0.6, -1.0, 0.6) - glm::dvec3(0.9, 0.5, 0.6);
    const double d = glm::length(toImage), whole = double(kMirrorKr.x) * (-toImage.y / d) / (d * d);
    EXPECT_GT(rays.mirrored[receiver].x / whole, 0.005);
    EXPECT_LT(rays.mirrored[receiver].x / whole, 0.25);
}

// scenes/mirror_point_light.gltf: a closed 1 m room, the ceiling a mirror (k_r 0.9), a point light
// at (0.5, 0.6, 0.5) over a 40 cm baffle 1 cm below it that hides it from the floor.
struct LitRoom {
    Scene scene;
    PatchMesh mesh;
    explicit LitRoom(bool blackMirror) {
        scene = loadScene(test::scenePath("mirror_point_light.gltf"));
        if (blackMirror)
            for (Material& m : scene.materials)
                if (m.name == "mirror") {  // metallic 0, base colour 0: rho 0 and k_r 0
                    m.metallic = 0.0f, m.baseColor = glm::vec3(0.0f);
                    m.metalReflectance = glm::vec3(0.0f), m.rho = glm::vec3(0.0f);
                }
        MeshingOptions options;
        options.maxPatches = 600;
        mesh = meshScene(scene, options);
    }
    bool floor(uint32_t p) const { return mesh.patches[p].centre.y < 1e-3f && mesh.patches[p].normal.y > 0.99f; }
};

TEST(MirrorLights, FloorSeesThePointLightOnlyInTheMirror) {
    // The first shot on the floor: nothing direct (the baffle), and through the mirror exactly the
    // image's k_r I cos / d^2 where the segment from the patch to the image (0.5, 1.4, 0.5) misses the
    // baffle (the baffle also shadows the mirror -> floor leg: a square of half-width 0.2 / (1 -
    // 0.59 / 1.4) = 0.35 m round the centre), patches straddling that shadow's edge left out; 2 %
    // per patch covers cos / d^2's variation over a patch (~(0.05 / 1.2)^2) and the strata. With the
    // mirror black, no first shot on the floor at all.
    const LitRoom room(false), black(true);
    RadiositySettings settings;
    const RadiosityProblem lit = radiosityProblem(room.scene, room.mesh, directLightOptions(settings), nullptr);
    const RadiosityProblem dark = radiosityProblem(black.scene, black.mesh, directLightOptions(settings), nullptr);
    const RadiosityProblem base = RadiosityProblem::fromScene(room.scene, room.mesh);
    const double kr = 0.9, I = 0.2, rho = 0.75;
    const glm::dvec3 image(0.5, 1.4, 0.5);
    size_t floorPatches = 0, litChecked = 0, shadowChecked = 0;
    double floorFlux = 0.0;
    ASSERT_EQ(lit.mirroredShot.size(), room.mesh.size());
    for (uint32_t p = 0; p < room.mesh.size(); ++p) {
        if (!room.floor(p)) continue;
        ++floorPatches;
        const glm::dvec3 firstShot = lit.emission[p] - base.emission[p];
        // Only through the mirror: the whole first shot is the mirrored part.
        EXPECT_NEAR(firstShot.x, lit.mirroredShot[p].x, 1e-12) << p;
        floorFlux += firstShot.x * lit.area[p];
        const glm::dvec3 c(room.mesh.patches[p].centre);
        const double half = std::sqrt(lit.area[p]) / 2.0;  // the patches are squares here
        // Where the patch's segment to the image crosses y = 0.59: offset from the centre.
        const double f = 1.0 - 0.59 / 1.4;
        const double ox = std::fabs(c.x - 0.5) * f, oz = std::fabs(c.z - 0.5) * f, edge = half * f;
        const bool clear = ox - edge > 0.2 || oz - edge > 0.2, hidden = ox + edge < 0.2 && oz + edge < 0.2;
        const glm::dvec3 toImage = image - c;
        const double d = glm::length(toImage);
        const double expected = rho * kr * I * (toImage.y / d) / (d * d);
        if (clear) {
            EXPECT_NEAR(firstShot.x / expected, 1.0, 0.02) << "floor patch at " << c.x << ", " << c.z;
            ++litChecked;
        } else if (hidden) {
            EXPECT_EQ(firstShot.x, 0.0) << "floor patch at " << c.x << ", " << c.z;
            ++shadowChecked;
        }
        EXPECT_EQ(dark.emission[p], base.emission[p]) << "black mirror: no first shot on the floor";
    }
    EXPECT_GT(floorPatches, 20u);
    EXPECT_GT(litChecked, 10u);
    EXPECT_GT(shadowChecked, 4u);
    EXPECT_GT(floorFlux, 0.0);
    EXPECT_TRUE(dark.mirroredShot.empty());

    // --max-depth 0 (mirrors absorb): no images either.
    settings.specular.maxDepth = 0;
    const RadiosityProblem absorbing = radiosityProblem(room.scene, room.mesh, directLightOptions(settings), nullptr);
    EXPECT_TRUE(absorbing.mirroredShot.empty());
}

TEST(MirrorLights, RadiosityWithoutDirectKeepsTheMirroredShot) {
    // R = B - (E_problem - E_scene - M) - rho H_area: the part through mirrors, M, stays in R (the
    // pixel pass cannot add it back); the rest of the first shot is taken out.
    const LitRoom room(false);
    RadiositySettings settings;
    const RadiosityProblem problem = radiosityProblem(room.scene, room.mesh, directLightOptions(settings), nullptr);
    const RadiosityProblem base = RadiosityProblem::fromScene(room.scene, room.mesh);
    std::vector<glm::dvec3> B(problem.size(), glm::dvec3(10.0));  // any B above E
    const std::vector<glm::dvec3> R = radiosityWithoutDirect(room.scene, room.mesh, B, problem.emission,
                                                             problem.mirroredShot, 16);
    size_t mirrored = 0, direct = 0;
    for (size_t i = 0; i < problem.size(); ++i) {
        const glm::dvec3 unmirrored = problem.emission[i] - base.emission[i] - problem.mirroredShot[i];
        EXPECT_NEAR(R[i].x, B[i].x - unmirrored.x, 1e-9) << i;  // no area emitter here: H_area = 0
        mirrored += problem.mirroredShot[i].x > 0.0;
        direct += unmirrored.x > 0.0;
    }
    EXPECT_GT(mirrored, 10u);
    EXPECT_GT(direct, 10u);  // the walls above the baffle see the light directly
}

TEST(MirrorLights, DirectPixelAndPatchImagesAgreeInMean) {
    // --direct pixel adds each pixel's unmirrored direct light by shadow rays and takes the rest,
    // the mirrored first shot included, from the patches; --direct patch shows B. Their means agree
    // within 2 % (measured 0.9911 at 64 x 64: the pixel image's shadow edges are sharp, the patches'
    // spread). Losing the mirrored shot (taking it out of B as if the pixels added it back, as before
    // this test) reads 0.799 here.
    // The same with elements (Jacobi over patches x elements: ElementSolution::elementMirroredShot),
    // on 300 patches (225 after meshing, 5 157 elements; 8 476 from 600 took three times as long):
    // measured 0.9954.
    const std::string scene = test::scenePath("mirror_point_light.gltf").string();
    for (const std::string extra : {" --max-patches 600", " --max-patches 300 --solver jacobi --subdivide-threshold 0.1"}) {
        const std::string args = "--device cpu --width 48 --height 48" + extra;
        const test::Rendered pixel = test::renderWithStats(scene, "mirror_lights_pixel", args + " --direct pixel");
        const test::Rendered patch = test::renderWithStats(scene, "mirror_lights_patch", args + " --direct patch");
        ASSERT_FALSE(pixel.image.rgb.empty());
        ASSERT_FALSE(patch.image.rgb.empty());
        double a = 0.0, b = 0.0;
        for (float v : pixel.image.rgb) a += v;
        for (float v : patch.image.rgb) b += v;
        EXPECT_NEAR(a / b, 1.0, 0.02) << args;
    }
}

}  // namespace
}  // namespace luz
