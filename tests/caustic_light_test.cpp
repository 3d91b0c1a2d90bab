// The punctual lights' light through glass and curved mirrors (raytrace/light/specular/caustic_light.h: light
// rays into the radiosity's first shot). Physics checked: a convex mirror sphere sends on exactly
// k_r times the flux it intercepts, I times its solid angle seen from the light (the facets' own,
// summed by Van Oosterom & Strackee's formula); a glass slab passes (1 - F)^2 of a point or a
// directional light onto the floor below it, F = ((n - 1) / (n + 1))^2 at normal incidence; light
// rays through a flat mirror whose images are left out give the images' irradiance per patch, and
// add nothing where the images cover it (nothing counted twice); a closed room lit by a point light
// beside a lossless mirror sphere absorbs all the light's power, 4 pi I (none lost in the sphere).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/light/specular/caustic_light.h"
#include "raytrace/light/direct_light.h"
#include "raytrace/light/punctual_lights.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/render_run.h"
#include "support/test_support.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

struct Room {
    Scene scene;
    PatchMesh mesh;
    bool diffuse(uint32_t p) const { return !scene.materials.at(mesh.patches[p].material).specular(); }
};

// Meshes (material 0, 1, ... in order) written as glTF, loaded, lit by `lights` and meshed.
Room room(const std::string& name, const std::vector<test::GltfMesh>& meshes, std::vector<PunctualLight> lights,
          float patchSize) {
    const auto path = test::scratchDir(name) / "scene.gltf";
    test::writeFile(path, test::gltfScene(meshes, test::GltfCamera{{0.5f, 0.5f, 0.95f}, {0.5f, 0.5f, 0.0f}, 1.2f}));
    Room r;
    r.scene = loadScene(path);
    r.scene.lights = std::move(lights);
    MeshingOptions meshing;
    meshing.patchSize = patchSize;
    r.mesh = meshScene(r.scene, meshing);
    return r;
}

// Material m made smooth glass (transmission 1, clear, ior 1.5), as materials.h derives it.
void makeGlass(Scene& scene, uint32_t m) {
    Material& g = scene.materials.at(m);
    g.metallic = 0.0f, g.roughness = 0.0f, g.transmission = 1.0f, g.ior = 1.5f;
    g.rho = glm::vec3(0.0f);
    g.metalReflectance = glm::vec3(0.0f);
    g.dielectricWeight = 1.0f;
    g.transmissionTint = glm::vec3(1.0f);
}

CausticLight caustics(const Room& r, uint32_t raysPerPatch, std::vector<uint32_t> imageDepth = {}) {
    const auto paths = makeSpecularPaths(r.scene, r.mesh, SpecularPathOptions{5, 0.01f});
    EXPECT_NE(paths, nullptr);
    CausticOptions options;
    options.raysPerPatch = raysPerPatch;
    return computeCausticLight(r.mesh, *paths, punctualLightData(r.scene.lights), imageDepth, options);
}

// The solid angle of triangle (a, b, c) seen from o (Van Oosterom & Strackee 1983).
double solidAngle(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 o) {
    a -= o, b -= o, c -= o;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double numerator = std::fabs(glm::dot(a, glm::cross(b, c)));
    const double denominator = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    return 2.0 * std::atan2(numerator, denominator);
}

PunctualLight pointLight(glm::vec3 position, glm::vec3 intensity) {
    PunctualLight l;
    l.position = position;
    l.intensity = intensity;
    return l;
}

TEST(CausticLight, AConvexMirrorSendsOnKrTimesTheFluxItIntercepts) {
    // A closed 1 m box (diffuse, rho 0.5) around a mirror sphere with its NORMALs (k_r 0.9 grey,
    // r 0.2 m at the centre), a point light 0.35 m above the sphere's centre. Every ray that meets
    // the sphere is reflected once (a convex mirror: the reflected ray leaves it) and lands on a
    // wall, so sum_j H_j A_j = k_r I Omega, Omega the solid angle of the sphere's facets from the
    // light. Nothing else may land: the direct light (I (4 pi - Omega) here) is the shadow rays'.
    // Stratified rays, 512 a patch: noise well under 0.2 %; bound 0.5 %. The direct light counted
    // too, or k_r left out, is 10x or 11 % off.
    const glm::vec3 centre(0.5f), I(1.0f, 0.5f, 0.25f), at(0.5f, 0.85f, 0.5f);
    test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    test::GltfMesh sphere = test::uvSphere(centre, 0.2f, 16, 32, true);
    sphere.baseColor = glm::vec3(0.9f), sphere.metallic = 1.0f, sphere.roughness = 0.0f;
    const Room r = room("CausticLight_convex", {walls, sphere}, {pointLight(at, I)}, 0.25f);
    const CausticLight c = caustics(r, 512);
    ASSERT_EQ(c.irradiance.size(), r.mesh.size());
    double omega = 0.0;
    const std::vector<uint32_t> indices = r.mesh.triangleIndices(), patches = r.mesh.trianglePatches();
    for (size_t t = 0; t < patches.size(); ++t) {
        if (r.diffuse(patches[t])) continue;
        const glm::dvec3 a(r.mesh.vertices[indices[3 * t]]), b(r.mesh.vertices[indices[3 * t + 1]]),
            d(r.mesh.vertices[indices[3 * t + 2]]);
        if (glm::dot(glm::cross(b - a, d - a), glm::dvec3(at) - a) > 0.0) omega += solidAngle(a, b, d, glm::dvec3(at));
    }
    ASSERT_NEAR(omega, 2.0 * kPi * (1.0 - std::sqrt(1.0 - 0.04 / (0.35 * 0.35))), 0.03);  // the sphere's, about
    glm::dvec3 landed(0.0);
    for (uint32_t p = 0; p < r.mesh.size(); ++p) {
        if (!r.diffuse(p)) EXPECT_EQ(c.irradiance[p], glm::dvec3(0.0)) << "the sphere holds no light of its own";
        landed += c.irradiance[p] * double(r.mesh.patches[p].area);
    }
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(landed[ch] / (0.9 * I[ch] * omega), 1.0, 5e-3) << "channel " << ch;
    EXPECT_GT(c.stats.landings, 1000u);
    EXPECT_LT(c.stats.markedFraction, 0.25);  // only directions towards the sphere were traced
}

// A glass pane 1 cm thick, 60 x 60 cm, at y = 0.5 over the floor's middle: its two faces only (top
// facing up, bottom facing down), so no light enters or leaves by its edges. (A closed slab's edges
// send light on by total internal reflection: 9 % more under its middle here, which is physics,
// but not this test's closed form.)
std::vector<test::GltfMesh> pane() {
    test::GltfMesh top = test::quadY(0.2f, 0.2f, 0.8f, 0.8f, 0.505f, true, glm::vec3(1.0f));
    test::GltfMesh bottom = test::quadY(0.2f, 0.2f, 0.8f, 0.8f, 0.495f, false, glm::vec3(1.0f));
    return {top, bottom};
}

// The 1 m room (10 cm patches) with the pane, lit by `light`; or the open floor and the pane alone.
Room paneRoom(const std::string& name, PunctualLight light, bool closed) {
    std::vector<test::GltfMesh> meshes = pane();
    meshes.insert(meshes.begin(), closed ? test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f))
                                         : test::quadY(0.0f, 0.0f, 1.0f, 1.0f, 0.0f, true, glm::vec3(0.5f)));
    Room r = room(name, meshes, {light}, 0.1f);
    makeGlass(r.scene, 1);
    makeGlass(r.scene, 2);
    return r;
}

// The floor patches (centre y = 0, facing up) whose centre lies within x, z in [0.3, 0.7].
std::vector<uint32_t> floorUnderPane(const Room& r) {
    std::vector<uint32_t> out;
    for (uint32_t p = 0; p < r.mesh.size(); ++p) {
        const Patch& q = r.mesh.patches[p];
        if (r.diffuse(p) && q.centre.y < 1e-3f && q.normal.y > 0.99f && q.centre.x > 0.3f && q.centre.x < 0.7f &&
            q.centre.z > 0.3f && q.centre.z < 0.7f)
            out.push_back(p);
    }
    return out;
}

TEST(CausticLight, AGlassPanePassesTheFresnelShareOfAPointLight) {
    // A point light 0.4 m above the pane's centre. Through two parallel faces a ray keeps its
    // direction, shifted: the floor sees the light as from its image t (1 - 1 / n) = 3.33 mm lower
    // (paraxial; 3.44 mm at the 13 degrees of the farthest patch centre: 0.02 % in H), weighted
    // (1 - F)^2 = 0.9216, F = 0.04 (within 0.1 % out to 24 degrees); the inner reflections
    // ((1 - F)^2 F^2 = 0.15 %) fall below --min-weight 0.01 and are cut, as in the ray pass. So each
    // floor patch under the pane's middle gets 0.9216 x the shadow rays' irradiance from that image
    // in the room without the pane. Stratified rays, 2 048 a patch: noise about 0.2 %; bound 0.6 %.
    // The image at the light itself (no shift) is 0.75 % off under the middle; no Fresnel, 8.5 %.
    const glm::vec3 at(0.5f, 0.9f, 0.5f);
    const Room r = paneRoom("CausticLight_pane_point", pointLight(at, glm::vec3(2.0f)), true);
    const CausticLight c = caustics(r, 2048);
    DirectLightOptions plain;
    plain.mirrorBounces = 0;  // shadow rays only
    const Room bare = room("CausticLight_pane_bare", {test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f))},
                           {pointLight(at - glm::vec3(0.0f, 0.01f / 3.0f, 0.0f), glm::vec3(2.0f))}, 0.1f);
    const DirectLight direct = computeDirectLight(bare.scene, bare.mesh, plain);
    const std::vector<uint32_t> floor = floorUnderPane(r), bareFloor = floorUnderPane(bare);
    ASSERT_EQ(floor.size(), 16u);
    ASSERT_EQ(bareFloor.size(), floor.size());
    for (size_t k = 0; k < floor.size(); ++k) {
        ASSERT_LT(glm::length(r.mesh.patches[floor[k]].centre - bare.mesh.patches[bareFloor[k]].centre), 1e-5f);
        const double expected = 0.9216 * direct.irradiance[bareFloor[k]].x;
        EXPECT_NEAR(c.irradiance[floor[k]].x / expected, 1.0, 6e-3) << "floor patch " << k;
    }
}

TEST(CausticLight, AGlassPanePassesTheFresnelShareOfADirectionalLight) {
    // Straight down: every ray crosses both faces at normal incidence, H = (1 - F)^2 E on the
    // floor under the pane, exactly (the plane of rays is stratified over the pane's shadow).
    PunctualLight sun;
    sun.type = LightType::directional;
    sun.direction = {0.0f, -1.0f, 0.0f};
    sun.intensity = glm::vec3(3.0f);
    // In the closed room the ceiling shades the floor from the sun (its back absorbs the rays).
    const Room r = paneRoom("CausticLight_pane_sun", sun, true);
    const CausticLight closed = caustics(r, 512);
    for (uint32_t p : floorUnderPane(r)) EXPECT_EQ(closed.irradiance[p], glm::dvec3(0.0)) << "patch " << p;
    // The floor and the pane alone, open to the sun.
    const Room open = paneRoom("CausticLight_pane_sun_open", sun, false);
    const CausticLight c = caustics(open, 512);
    const std::vector<uint32_t> under = floorUnderPane(open);
    ASSERT_EQ(under.size(), 16u);
    for (uint32_t p : under) EXPECT_NEAR(c.irradiance[p].x / (0.9216 * 3.0), 1.0, 5e-3) << "patch " << p;
}

TEST(CausticLight, RaysThroughAFlatMirrorGiveItsImagesIrradianceAndNothingTwice) {
    // A flat mirror (no NORMALs, k_r 0.8) 60 x 60 cm just above the floor of the closed 1 m box,
    // a point light 0.7 m above it. The images (mirror_lights.h) give each ceiling and wall patch
    // its light through the mirror in closed form; light rays told the images are left out
    // (image depth 0) must find the same (two independent methods: bound 0.5 % on the total, 1.5 %
    // on each patch the mirror lights whole, where the images' 16 points a patch are exact), and,
    // told the images cover it (depth 5), add exactly nothing; so luz's first shot with light rays
    // on equals the images'.
    const glm::vec3 at(0.5f, 0.71f, 0.5f), image(0.5f, 2.0f * 0.01f - 0.71f, 0.5f);
    test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    test::GltfMesh mirror = test::quadY(0.2f, 0.2f, 0.8f, 0.8f, 0.01f, true, glm::vec3(0.8f));
    mirror.metallic = 1.0f, mirror.roughness = 0.0f;
    const Room r = room("CausticLight_flat_mirror", {walls, mirror}, {pointLight(at, glm::vec3(1.0f))}, 0.1f);
    DirectLightOptions imagesOnly;
    imagesOnly.caustics.raysPerPatch = 0;
    const DirectLight images = computeDirectLight(r.scene, r.mesh, imagesOnly);
    ASSERT_EQ(images.mirrored.size(), r.mesh.size());
    const CausticLight rays = caustics(r, 1024, {0});
    double sumImages = 0.0, sumRays = 0.0;
    for (uint32_t p = 0; p < r.mesh.size(); ++p) {
        sumImages += images.mirrored[p].x * r.mesh.patches[p].area;
        sumRays += rays.irradiance[p].x * r.mesh.patches[p].area;
    }
    ASSERT_GT(sumImages, 0.0);
    EXPECT_NEAR(sumRays / sumImages, 1.0, 5e-3);
    // Lit whole: every corner's line to the image crosses the mirror's plane inside the mirror.
    const auto litWhole = [&](const Patch& q) {
        for (uint32_t k = 0; k < q.cornerCount; ++k) {
            const glm::vec3 x = r.mesh.vertices[q.corners[k]];
            if (!(x.y > 0.011f)) return false;
            const glm::vec3 m = x + (x.y - 0.01f) / (x.y - image.y) * (image - x);
            if (m.x < 0.201f || m.x > 0.799f || m.z < 0.201f || m.z > 0.799f) return false;
        }
        return true;
    };
    int compared = 0;
    for (uint32_t p = 0; p < r.mesh.size(); ++p)
        if (r.diffuse(p) && litWhole(r.mesh.patches[p])) {
            EXPECT_NEAR(rays.irradiance[p].x / images.mirrored[p].x, 1.0, 0.015) << "patch " << p;
            ++compared;
        }
    EXPECT_GT(compared, 100);
    const CausticLight covered = caustics(r, 512, {5});
    for (uint32_t p = 0; p < r.mesh.size(); ++p) EXPECT_EQ(covered.irradiance[p], glm::dvec3(0.0)) << "patch " << p;
    const DirectLight both = computeDirectLight(r.scene, r.mesh);
    EXPECT_GT(both.stats.caustics.rays, 0u);
    EXPECT_EQ(both.mirrored, images.mirrored);
}

TEST(CausticLight, AClosedRoomWithAMirrorSphereAbsorbsAllOfAPointLightsPower) {
    // Walls of rho 0.5, a lossless mirror sphere (k_r 1), a point light of intensity I: at
    // equilibrium the walls absorb the light's whole power 4 pi I, (1 - rho) H_j A_j each, and
    // B_j = rho H_j, so sum_j B_j A_j = rho / (1 - rho) 4 pi I = 4 pi I. The sphere intercepts 9 % of
    // the power: without the light rays the first shot loses it (a 9 % deficit). Bound 1 %: the
    // hemicubes' row sums and the solve's 1e-4 unshot remainder.
    const glm::vec3 centre(0.5f);
    test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    test::GltfMesh sphere = test::uvSphere(centre, 0.2f, 16, 32, true);
    sphere.baseColor = glm::vec3(1.0f), sphere.metallic = 1.0f, sphere.roughness = 0.0f;
    const Room r = room("CausticLight_furnace", {walls, sphere}, {pointLight({0.5f, 0.85f, 0.5f}, glm::vec3(1.0f))}, 0.1f);
    RadiositySettings settings;
    settings.solve.tolerance = 1e-4;
    const RadiositySolution s = solveRadiosityCpu(r.scene, r.mesh, settings);
    double power = 0.0;
    for (uint32_t p = 0; p < r.mesh.size(); ++p)
        if (r.diffuse(p)) power += s.result.radiosity[p].x * r.mesh.patches[p].area;
    EXPECT_NEAR(power / (4.0 * kPi), 1.0, 0.01);
    EXPECT_GT(s.directLight.caustics.landings, 0u);
}

// Hostile set-ups: whatever the geometry, light rays never deliver more than the light emits
// towards the specular surfaces (4 pi I at most; k <= 1 at every bounce), scale exactly with the
// intensity, and stay finite.
struct Hostile {
    const char* name;
    std::vector<test::GltfMesh> meshes;  // material 0 diffuse walls, the others specular
    bool glass;                          // materials 1.. made glass (else metal as written)
    PunctualLight light;
};

std::vector<Hostile> hostileSetups() {
    const test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    test::GltfMesh chrome = test::uvSphere(glm::vec3(0.5f), 0.2f, 12, 24, true);
    chrome.baseColor = glm::vec3(1.0f), chrome.metallic = 1.0f, chrome.roughness = 0.0f;
    test::GltfMesh up = test::quadY(0.2f, 0.2f, 0.8f, 0.8f, 0.3f, true, glm::vec3(1.0f));
    test::GltfMesh down = test::quadY(0.2f, 0.2f, 0.8f, 0.8f, 0.3f, false, glm::vec3(1.0f));
    up.metallic = down.metallic = 1.0f, up.roughness = down.roughness = 0.0f;
    PunctualLight spot;
    spot.type = LightType::spot;
    spot.position = {0.5f, 0.95f, 0.5f};
    spot.direction = {0.0f, -1.0f, 0.0f};
    spot.intensity = glm::vec3(5.0f);
    spot.outerConeAngle = 0.3f;
    return {
        {"inside a glass sphere", {walls, chrome}, true, pointLight({0.5f, 0.5f, 0.5f}, glm::vec3(1.0f))},
        {"inside a lossless mirror sphere", {walls, chrome}, false, pointLight({0.5f, 0.52f, 0.5f}, glm::vec3(1.0f))},
        {"on a mirror's surface", {walls, chrome}, false, pointLight({0.5f, 0.7f, 0.5f}, glm::vec3(1.0f))},
        {"coincident mirror faces back to back", {walls, up, down}, false, pointLight({0.5f, 0.8f, 0.5f}, glm::vec3(2.0f))},
        {"a spot at coincident mirrors", {walls, up, down}, false, spot},
    };
}

TEST(CausticLight, HostileSetUpsStayWithinTheLightsPower) {
    for (const Hostile& h : hostileSetups()) {
        Room r = room("CausticLight_hostile", h.meshes, {h.light}, 0.25f);
        if (h.glass)
            for (uint32_t m = 1; m < r.scene.materials.size(); ++m) makeGlass(r.scene, m);
        const CausticLight c = caustics(r, 64);
        ASSERT_EQ(c.irradiance.size(), r.mesh.size()) << h.name;
        double landed = 0.0;
        for (uint32_t p = 0; p < r.mesh.size(); ++p) {
            ASSERT_TRUE(std::isfinite(c.irradiance[p].x)) << h.name;
            ASSERT_GE(c.irradiance[p].x, 0.0) << h.name;
            landed += c.irradiance[p].x * r.mesh.patches[p].area;
        }
        const double power = 4.0 * kPi * h.light.intensity.x;
        EXPECT_LE(landed, power * 1.0001) << h.name;
        // Linear in the light: a million times brighter, a million times more, to float precision.
        Room bright = r;
        bright.scene.lights[0].intensity *= 1e6f;
        const CausticLight b = caustics(bright, 64);
        for (uint32_t p = 0; p < r.mesh.size(); ++p)
            ASSERT_NEAR(b.irradiance[p].x, 1e6 * c.irradiance[p].x, 1e-5 * std::max(1e6 * c.irradiance[p].x, 1e-30))
                << h.name << ", patch " << p;
        if (std::string(h.name) == "inside a glass sphere") {
            // All of it crosses the sphere: (1 - F)^2 ~ 0.92 of 4 pi I, less the inner reflections
            // cut by --min-weight, lands on the walls.
            EXPECT_GT(landed / power, 0.85) << h.name;
        }
        if (std::string(h.name) == "inside a lossless mirror sphere") EXPECT_EQ(landed, 0.0) << "light trapped";
    }
}

TEST(CausticLight, DirectPixelKeepsTheLightRaysInTheIndirectPart) {
    // scenes/point_lights.gltf (a point and a spot light, a chrome sphere with NORMALs): its light
    // rays brighten the walls by what the sphere reflects of the lights. --direct pixel's shadow rays
    // stop at the sphere, so that light must stay in the radiosity's indirect part: the light rays
    // must brighten the pixel image by the same factor as the patch image (the Gouraud B): measured
    // 1.0382 and 1.0393 (1.0386 and 1.0388 at the default mesh), bound 0.5 % apart; taken out with
    // the direct light, the pixel image gains nothing (red when indirect_light.cpp does not keep the
    // mirrored shot). 48 x 48, --spp 1, --quality draft (500 patches: four renders).
    const std::string scene = test::scenePath("point_lights.gltf").string(),
                      args = " --width 48 --height 48 --spp 1 --quality draft";
    double mean[2][2] = {};
    for (int pixel = 0; pixel < 2; ++pixel)
        for (int rays = 0; rays < 2; ++rays) {
            const test::Rendered r = test::renderWithStats(
                scene, "CausticLight_split", args + (pixel ? " --direct pixel" : " --direct patch") +
                                                 (rays ? " --caustic-rays 32" : " --caustic-rays 0"));
            ASSERT_FALSE(r.image.rgb.empty());
            for (float v : r.image.rgb) mean[pixel][rays] += v;
            EXPECT_EQ(r.stats["caustic_rays"].get<uint64_t>() > 0, rays == 1);
        }
    const double gainPatch = mean[0][1] / mean[0][0], gainPixel = mean[1][1] / mean[1][0];
    EXPECT_GT(gainPatch, 1.02);
    EXPECT_NEAR(gainPixel / gainPatch, 1.0, 5e-3) << "pixel gain " << gainPixel << ", patch gain " << gainPatch;
}

}  // namespace
}  // namespace luz
