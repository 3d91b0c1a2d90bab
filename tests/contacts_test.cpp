// No light leaks where surfaces meet or cross (radiosity/mesh/contacts.h, Baum et al. 1991), on
// scenes/contacts.gltf: a closed 1 m room, a block standing on the floor (footprint x 0.23 .. 0.47,
// z 0.57 .. 0.81), a 2 cm wall slab through the ceiling (x 0.56 .. 0.93, z 0.36 .. 0.38, up to
// y 1.24) and a ceiling light. The footprint and the slab are off the 0.1 m grid, so uncut patches
// straddle them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/mesh/contacts.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz {
namespace {

struct Rect {
    double x0, x1, z0, z1;
    bool inside(const glm::dvec3& p, double margin) const {
        return p.x > x0 + margin && p.x < x1 - margin && p.z > z0 + margin && p.z < z1 - margin;
    }
};
const Rect kFootprint{0.23, 0.47, 0.57, 0.81};
const Rect kSlab{0.56, 0.93, 0.36, 0.38};  // where the wall passes through the ceiling

bool isFloor(const Patch& p) { return p.normal.y > 0.999f && p.centre.y < 1e-4f; }
bool isCeiling(const Patch& p) { return p.normal.y < -0.999f && std::abs(p.centre.y - 1.0f) < 1e-4f; }
// The wall slab's sides above the ceiling (outside the room).
bool isWallAbove(const Patch& p) { return std::abs(p.normal.y) < 1e-3f && p.centre.y > 1.0f; }

// Points spread over a patch (corners, edge midpoints, centre and points between).
std::vector<glm::dvec3> samples(const PatchMesh& mesh, const Patch& p) {
    std::vector<glm::dvec3> out;
    const glm::dvec3 c(p.centre);
    for (uint32_t k = 0; k < p.cornerCount; ++k) {
        const glm::dvec3 a(mesh.vertices[p.corners[k]]), b(mesh.vertices[p.corners[(k + 1) % p.cornerCount]]);
        for (double s : {0.0, 0.25, 0.5, 0.75})
            for (double t : {0.02, 0.3, 0.6, 0.9}) out.push_back(c + (a + (b - a) * s - c) * t);
    }
    out.push_back(c);
    return out;
}

// A patch straddles the rectangle when samples of it lie inside and outside by more than 1e-4 m.
bool straddles(const PatchMesh& mesh, const Patch& p, const Rect& r) {
    bool in = false, out = false;
    for (const auto& s : samples(mesh, p)) {
        in |= r.inside(s, 1e-4);
        out |= !r.inside(s, -1e-4);
    }
    return in && out;
}

PatchMesh meshContacts(const Scene& scene, bool resolve, float size = 0.1f) {
    MeshingOptions o;
    o.patchSize = size;
    o.resolveContacts = resolve;
    return meshScene(scene, o);
}

TEST(Contacts, UncutMeshStraddlesTheFootprintAndTheSlab) {
    // The premise of the tests below: without the contact pass, patches straddle both contacts.
    const Scene scene = loadScene(test::scenePath("contacts.gltf"));
    const PatchMesh mesh = meshContacts(scene, false);
    size_t floor = 0, ceiling = 0;
    for (const auto& p : mesh.patches) {
        floor += isFloor(p) && straddles(mesh, p, kFootprint);
        ceiling += isCeiling(p) && straddles(mesh, p, kSlab);
    }
    EXPECT_GT(floor, 4u);
    EXPECT_GT(ceiling, 2u);
    EXPECT_EQ(mesh.contacts.patchesCut, 0u);
}

TEST(Contacts, NoPatchStraddlesAContactAndHiddenPartsAreCulled) {
    const Scene scene = loadScene(test::scenePath("contacts.gltf"));
    const PatchMesh mesh = meshContacts(scene, true);
    double floorArea = 0.0;
    for (const auto& p : mesh.patches) {
        if (isFloor(p)) {
            EXPECT_FALSE(straddles(mesh, p, kFootprint)) << "floor patch at " << p.centre.x << ", " << p.centre.z;
            EXPECT_FALSE(kFootprint.inside(glm::dvec3(p.centre), 0.0)) << "floor under the block kept";
            floorArea += p.area;
        }
        if (isCeiling(p)) {
            EXPECT_FALSE(straddles(mesh, p, kSlab)) << "ceiling patch at " << p.centre.x << ", " << p.centre.z;
            EXPECT_FALSE(kSlab.inside(glm::dvec3(p.centre), 0.0)) << "ceiling inside the slab kept";
        }
        // The slab's sides are cut at the ceiling: no patch spans y = 1.
        if (std::abs(p.normal.y) < 1e-3f && p.centre.y > 0.5f && p.centre.x > 0.55f && p.centre.x < 0.94f &&
            p.centre.z > 0.35f && p.centre.z < 0.39f) {
            float lo = 2.0f, hi = -2.0f;
            for (uint32_t k = 0; k < p.cornerCount; ++k)
                lo = std::min(lo, mesh.vertices[p.corners[k]].y), hi = std::max(hi, mesh.vertices[p.corners[k]].y);
            EXPECT_FALSE(lo < 1.0f - 1e-4f && hi > 1.0f + 1e-4f) << "slab patch spans the ceiling at y " << lo << " .. " << hi;
        }
    }
    // The floor keeps exactly its area outside the footprint (float corners: 1e-5 relative).
    EXPECT_NEAR(floorArea, 1.0 - 0.24 * 0.24, 1e-5);
    EXPECT_GT(mesh.contacts.patchesCut, 8u);
    EXPECT_GT(mesh.contacts.hiddenCulled, 4u);
}

TEST(Contacts, CutMeshHasNoTJunctions) {
    // Every vertex that lies inside an edge of a patch of its surface is a corner of that patch:
    // the Gouraud mesh has no cracks (the mesher's guarantee, kept by mending the neighbours).
    const Scene scene = loadScene(test::scenePath("contacts.gltf"));
    const PatchMesh mesh = meshContacts(scene, true);
    std::vector<bool> used(mesh.vertices.size(), false);
    for (const auto& p : mesh.patches)
        for (uint32_t k = 0; k < p.cornerCount; ++k) used[p.corners[k]] = true;
    size_t tJunctions = 0;
    for (const auto& p : mesh.patches)
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            const glm::dvec3 a(mesh.vertices[p.corners[k]]), b(mesh.vertices[p.corners[(k + 1) % p.cornerCount]]);
            const double length = glm::distance(a, b);
            for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
                if (!used[v] || mesh.vertexSurface[v] != p.surface) continue;
                const glm::dvec3 q(mesh.vertices[v]);
                const double t = glm::dot(q - a, b - a) / (length * length);
                if (t * length > 1e-6 && (1.0 - t) * length > 1e-6 && glm::distance(a + (b - a) * t, q) < 1e-6) ++tJunctions;
            }
        }
    EXPECT_EQ(tJunctions, 0u);
    for (const auto& p : mesh.patches)
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            const glm::dvec3 a(mesh.vertices[p.corners[k]]), b(mesh.vertices[p.corners[(k + 1) % p.cornerCount]]);
            const double length = glm::distance(a, b);
            for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
                if (!used[v] || mesh.vertexSurface[v] != p.surface) continue;
                const glm::dvec3 q(mesh.vertices[v]);
                const double t = glm::dot(q - a, b - a) / (length * length);
                if (t * length > 1e-6 && (1.0 - t) * length > 1e-6 && glm::distance(a + (b - a) * t, q) < 1e-6)
                    printf("T: v %u (%g %g %g) on edge %u-%u (%g %g %g)-(%g %g %g) t %g dist %g\n", v, q.x, q.y, q.z, p.corners[k], p.corners[(k + 1) % p.cornerCount], a.x, a.y, a.z, b.x, b.y, b.z, t, glm::distance(a + (b - a) * t, q));
            }
        }
    EXPECT_GT(mesh.contacts.patchesMended, 0u);  // the cuts did end inside patches and were mended
}

RadiositySolution solve(const Scene& scene, const PatchMesh& mesh, Solver solver, bool fallbackRays = false) {
    RadiositySettings s;
    s.solver = solver;
    s.fallbackRays = fallbackRays;
    s.hemicube = 64;
    s.solve.tolerance = 1e-4;
    return solveRadiosityCpu(scene, mesh, s);
}

double maxNonEmitter(const Scene& scene, const PatchMesh& mesh, const std::vector<glm::dvec3>& B) {
    double m = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i)
        if (!scene.materials[mesh.patches[i].material].emits()) m = std::max({m, B[i].x, B[i].y, B[i].z});
    return m;
}

double maxAboveCeiling(const PatchMesh& mesh, const std::vector<glm::dvec3>& B) {
    double m = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i)
        if (isWallAbove(mesh.patches[i])) m = std::max({m, B[i].x, B[i].y, B[i].z});
    return m;
}

TEST(Contacts, WallAboveTheCeilingReceivesNothing) {
    const Scene scene = loadScene(test::scenePath("contacts.gltf"));
    const PatchMesh mesh = meshContacts(scene, true);
    // Gathering: the slab's sides above the ceiling see only the ceiling's back and the open sky.
    const auto gathered = solve(scene, mesh, Solver::gaussSeidel).result.radiosity;
    EXPECT_EQ(maxAboveCeiling(mesh, gathered), 0.0);
    // Shooting with the fallback's segment test (shooting.h): nothing but the display's ambient
    // term rho * R * (unshot power / area), at most 0.7 / 0.3 * 1e-4 * (emitted power / area) with
    // the tolerance 1e-4.
    const auto shot = solve(scene, mesh, Solver::progressive, true).result.radiosity;
    double emitted = 0.0, area = 0.0;
    for (const auto& p : mesh.patches) {
        emitted += scene.materials[p.material].emittedRadiance.x * std::numbers::pi * p.area;
        area += p.area;
    }
    EXPECT_LE(maxAboveCeiling(mesh, shot), 0.7 / 0.3 * 1e-4 * emitted / area);
    // Without it (the default, as on the GPU), receivers no cell of the shooter's hemicube sees
    // are taken as visible when ahead of it: grazing pieces above the ceiling get a little from
    // shooters across the room. Bounded here (measured below).
    const auto plain = solve(scene, mesh, Solver::progressive).result.radiosity;
    EXPECT_LT(maxAboveCeiling(mesh, plain), 1e-2 * maxNonEmitter(scene, mesh, plain));  // measured 0.35 %
    // Uncut, the lowest row straddles the ceiling and shooting lights it from the room.
    const PatchMesh uncut = meshContacts(scene, false);
    const auto leaked = solve(scene, uncut, Solver::progressive).result.radiosity;
    EXPECT_GT(maxAboveCeiling(uncut, leaked), 0.1 * maxNonEmitter(scene, uncut, leaked));
}

TEST(Contacts, FloorIsLitUpToTheBox) {
    // The block's +x and -z sides face the light. A floor patch against them sees about 80 % of
    // the light past the block's top edge (at 1.5 cm from a 0.3 m block, the light's strip
    // x < 0.435 is hidden), so it keeps at least 60 % of the radiosity 0.1 m further out: no dark
    // band at the box's base, and nothing lit under it (no floor patch is left there).
    const Scene scene = loadScene(test::scenePath("contacts.gltf"));
    for (Solver solver : {Solver::gaussSeidel, Solver::progressive}) {
        const PatchMesh mesh = meshContacts(scene, true);
        const auto B = solve(scene, mesh, solver).result.radiosity;
        size_t checked = 0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            const Patch& p = mesh.patches[i];
            if (!isFloor(p)) continue;
            ASSERT_FALSE(kFootprint.inside(glm::dvec3(p.centre), 0.0));
            double minX = 2, minZ = 2, maxZ = -2, maxX = -2;
            for (uint32_t k = 0; k < p.cornerCount; ++k) {
                const glm::vec3& v = mesh.vertices[p.corners[k]];
                minX = std::min(minX, double(v.x)), maxX = std::max(maxX, double(v.x));
                minZ = std::min(minZ, double(v.z)), maxZ = std::max(maxZ, double(v.z));
            }
            glm::dvec3 further(p.centre);
            if (std::abs(minX - kFootprint.x1) < 1e-5 && p.centre.z > kFootprint.z0 && p.centre.z < kFootprint.z1)
                further.x += 0.1;  // against the +x side
            else if (std::abs(maxZ - kFootprint.z0) < 1e-5 && p.centre.x > kFootprint.x0 && p.centre.x < kFootprint.x1)
                further.z -= 0.1;  // against the -z side
            else
                continue;
            // The floor patch whose centre is nearest the point 0.1 m further out.
            size_t best = i;
            for (size_t j = 0; j < mesh.size(); ++j)
                if (isFloor(mesh.patches[j]) &&
                    glm::distance(glm::dvec3(mesh.patches[j].centre), further) < glm::distance(glm::dvec3(mesh.patches[best].centre), further))
                    best = j;
            EXPECT_GE(B[i].x, 0.6 * B[best].x) << solverName(solver) << " at " << p.centre.x << ", " << p.centre.z;
            ++checked;
        }
        EXPECT_GE(checked, 4u);
    }
}

TEST(Contacts, FurnaceWithABoxOnTheFloorAndAWallThroughTheCeiling) {
    // Energy balance: every surface emits pi (L_e = 1) and reflects 0.5, so in the closed room
    // every visible patch has B = E / (1 - rho) = 2 pi, however the box and the wall cut it up
    // (the light is left out: its 0.1 mm gap to the ceiling is a near contact, not a touching one).
    // Run with the fallback's segment test (shooting.h), without it (the default), and uncut.
    Scene scene = loadScene(test::scenePath("contacts.gltf"));
    std::erase_if(scene.meshes, [&](const TriangleMesh& m) { return scene.materials[m.material].emits(); });
    for (auto& m : scene.materials) {
        m.emittedRadiance = glm::vec3(1.0f);
        m.rho = glm::vec3(0.5f);
    }
    // A patch touches a contact when a corner lies on the footprint's outline, on the slab's
    // outline on the ceiling, or on the ceiling's line across the slab.
    const auto onOutline = [](const glm::vec3& v, const Rect& r) {
        const bool inX = v.x >= r.x0 - 1e-5 && v.x <= r.x1 + 1e-5, inZ = v.z >= r.z0 - 1e-5 && v.z <= r.z1 + 1e-5;
        return (inX && inZ) && (std::abs(v.x - r.x0) < 1e-5 || std::abs(v.x - r.x1) < 1e-5 || std::abs(v.z - r.z0) < 1e-5 ||
                                std::abs(v.z - r.z1) < 1e-5);
    };
    for (int run = 0; run < 3; ++run) {
        const bool resolve = run < 2, rays = run == 0;
        const PatchMesh mesh = meshContacts(scene, resolve);
        RadiositySettings s;
        s.hemicube = 64;
        s.solve.tolerance = 1e-5;
        s.fallbackRays = rays;
        const auto B = solveRadiosityCpu(scene, mesh, s).result.radiosity;
        double worst = 0.0, worstAtContacts = 0.0, sum = 0.0, area = 0.0;
        size_t atContacts = 0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            const Patch& p = mesh.patches[i];
            if (p.centre.y > 1.0f + 1e-4f) continue;  // outside: the wall's top above the ceiling
            const double e = std::abs(B[i].x / (2.0 * std::numbers::pi) - 1.0);
            worst = std::max(worst, e);
            sum += B[i].x * p.area, area += p.area;
            bool touches = false;
            for (uint32_t k = 0; k < p.cornerCount; ++k) {
                const glm::vec3& v = mesh.vertices[p.corners[k]];
                const bool slab = std::abs(p.normal.y) < 1e-3f && kSlab.inside(glm::dvec3(p.centre), -0.005);
                touches |= (isFloor(p) && onOutline(v, kFootprint)) || (isCeiling(p) && onOutline(v, kSlab)) ||
                           (slab && std::abs(v.y - 1.0f) < 1e-5f);
            }
            if (touches) worstAtContacts = std::max(worstAtContacts, e), ++atContacts;
        }
        std::printf("run %d (contacts %s, fallback rays %s): mean %.4f, worst %.4f, at contacts %.4f (%zu)\n", run,
                    resolve ? "on" : "off", rays ? "on" : "off", sum / area / (2.0 * std::numbers::pi), worst,
                    worstAtContacts, atContacts);
        if (resolve && !rays) {
            // What is not modelled: the default fallback (as on the GPU: a receiver no cell of the
            // shooter's hemicube sees counts as visible when ahead of the shooter, since the
            // hemicube cannot tell) over-lights some tiny pieces against the contacts, which the
            // shooters behind the box cannot see (measured 13.2 %: the fan triangle 1 cm from the
            // block's +x side whose apex is the block's corner, made where the z = 0.81 cut ends on
            // the x = 0.47 one; 9.6 % when every cut ran the whole line across its patch; the same
            // run with the fallback's segment test, below, 2.1 %). Balanced on the whole (measured
            // 0.02 %).
            EXPECT_NEAR(sum / area, 2.0 * std::numbers::pi, 5e-3 * 2.0 * std::numbers::pi);
            EXPECT_LE(worst, 0.15);
        } else if (resolve) {
            // Energy balances: the area-weighted mean within 0.5 % (measured 0.003 %).
            EXPECT_NEAR(sum / area, 2.0 * std::numbers::pi, 5e-3 * 2.0 * std::numbers::pi);
            // The pieces against the contacts and everywhere within 3 % (measured 2.1 %, a piece
            // against a contact, with the cuts by segments; 1.6 % with whole-line cuts: the x = 1
            // wall's patches 7 cm behind the slab's end, 6.6 % before near receivers' closed forms
            // were averaged over four points, radiosity/solve/shooting/shooting.cpp).
            EXPECT_GT(atContacts, 20u);
            EXPECT_LE(worstAtContacts, 0.03);
            EXPECT_LE(worst, 0.03);
        } else {
            // Uncut, floor patches whose centres lie under the box gather nothing: B = E.
            EXPECT_GT(worst, 0.4);
        }
    }
}

}  // namespace
}  // namespace luz

namespace luz {
namespace {

// A hollow tube of `segments` sides (outer radius 0.1 m, inner 0.06 m, 0.15 m tall) standing on
// the block's top (y = 0.3) at the footprint's centre: its two walls touch the top along two
// concentric regular polygons of `segments` edges each, and the annulus between them is covered.
constexpr double kTubeOuter = 0.1, kTubeInner = 0.06, kBlockTop = 0.3;
const glm::dvec3 kTubeCentre(0.35, kBlockTop, 0.69);

Scene sceneWithTube(uint32_t segments) {
    Scene scene = loadScene(test::scenePath("contacts.gltf"));
    TriangleMesh tube;
    tube.name = "tube";
    tube.material = 0;  // white, one-sided
    const auto at = [&](double r, uint32_t k, double y) {
        const double a = 2.0 * std::numbers::pi * double(k % segments) / double(segments);
        return glm::vec3(glm::dvec3(kTubeCentre.x + r * std::cos(a), y, kTubeCentre.z - r * std::sin(a)));
    };
    const auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {  // counter-clockwise outward
        const uint32_t base = uint32_t(tube.positions.size());
        tube.positions.insert(tube.positions.end(), {a, b, c, d});
        for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) tube.indices.push_back(base + i);
    };
    const double y0 = kBlockTop, y1 = kBlockTop + 0.15;
    for (uint32_t k = 0; k < segments; ++k) {
        quad(at(kTubeOuter, k, y0), at(kTubeOuter, k + 1, y0), at(kTubeOuter, k + 1, y1), at(kTubeOuter, k, y1));
        quad(at(kTubeInner, k + 1, y0), at(kTubeInner, k, y0), at(kTubeInner, k, y1), at(kTubeInner, k + 1, y1));
        quad(at(kTubeInner, k, y1), at(kTubeOuter, k, y1), at(kTubeOuter, k + 1, y1), at(kTubeInner, k + 1, y1));
        quad(at(kTubeInner, k + 1, y0), at(kTubeOuter, k + 1, y0), at(kTubeOuter, k, y0), at(kTubeInner, k, y0));
    }
    for (const auto& p : tube.positions) scene.bounds.extend(p);
    scene.meshes.push_back(std::move(tube));
    return scene;
}

bool isBlockTop(const Patch& p) {
    return p.normal.y > 0.999f && std::abs(p.centre.y - float(kBlockTop)) < 1e-4f && kFootprint.inside(glm::dvec3(p.centre), 0.0);
}

// Inside the regular polygon of radius r (`segments` edges) by more than `margin` (negative: grown).
bool insidePolygon(const glm::dvec3& q, double r, uint32_t segments, double margin) {
    const double apothem = r * std::cos(std::numbers::pi / segments);
    for (uint32_t k = 0; k < segments; ++k) {
        const double phi = 2.0 * std::numbers::pi * (k + 0.5) / segments;
        if ((q.x - kTubeCentre.x) * std::cos(phi) - (q.z - kTubeCentre.z) * std::sin(phi) > apothem - margin) return false;
    }
    return true;
}

TEST(Contacts, TubeOnABlockCutsItsTopIntoPiecesLinearInTheSegments) {
    // The block's top (0.24 m square, meshed at 0.1 m: a few patches) is touched along 2n segments.
    // Cutting each patch along the whole line of every segment crossing it gives O(n^2) pieces (and
    // hundreds of full-length slivers at n = 48); cutting only the pieces a segment passes through
    // gives at most a few pieces per segment. Bound: 4 pieces per segment on the top (2n of them)
    // plus 16 for the top's own patches and the neighbours' mending, at n = 24, 48 and 96.
    for (uint32_t n : {24u, 48u, 96u}) {
        const Scene scene = sceneWithTube(n);
        const PatchMesh uncut = meshContacts(scene, false);
        size_t uncutTop = 0;
        for (const auto& p : uncut.patches) uncutTop += isBlockTop(p);
        const PatchMesh mesh = meshContacts(scene, true);
        size_t pieces = 0;
        double area = 0.0;
        for (const auto& p : mesh.patches) {
            if (!isBlockTop(p)) continue;
            ++pieces;
            area += p.area;
            // No light under the tube's walls: no kept piece reaches into the covered annulus (by
            // more than 1e-4 m), so none straddles either outline.
            for (const auto& s : samples(mesh, p))
                EXPECT_FALSE(insidePolygon(s, kTubeOuter, n, 1e-4) && !insidePolygon(s, kTubeInner, n, -1e-4))
                    << "n " << n << ": block top piece at " << p.centre.x << ", " << p.centre.z << " reaches under the tube";
        }
        // The top keeps exactly its area outside the annulus (the pieces under it are culled).
        const double annulus = 0.5 * n * std::sin(2.0 * std::numbers::pi / n) * (kTubeOuter * kTubeOuter - kTubeInner * kTubeInner);
        EXPECT_NEAR(area, 0.24 * 0.24 - annulus, 1e-5) << "n " << n;
        EXPECT_LE(pieces, 4 * (2 * n) + 16) << "n " << n << " (uncut: " << uncutTop << " patches)";
        EXPECT_GT(pieces, n) << "n " << n;  // both outlines are followed: at least one piece per outer edge
        printf("n %u: block top %zu patches uncut, %zu pieces kept; whole mesh %zu patches, %zu cut, %zu mended, %zu culled\n", n, uncutTop,
               pieces, mesh.size(), mesh.contacts.patchesCut, mesh.contacts.patchesMended, mesh.contacts.hiddenCulled);
    }
}

}  // namespace
}  // namespace luz
