// Patches: the constant-radiosity pieces surfaces are cut into (quads where a surface is made
// of quads, triangles elsewhere, or groups of small input triangles), with the shared vertices
// Gouraud shading interpolates over.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

// What the mesher's contact pass did (radiosity/mesh/contacts.h).
struct ContactReport {
    size_t patchesCut = 0;     // patches split along contact lines
    size_t patchesMended = 0;  // neighbours split into fans around the T-junctions the cuts made
    size_t hiddenCulled = 0;   // patches removed as hidden
    double hiddenArea = 0.0;   // m^2 they covered
};

// What the mesher's clustering across surfaces did (radiosity/mesh/clustering.h); zeros when it did not run.
struct ClusteringReport {
    size_t patchesBefore = 0;     // patches before clustering
    size_t clusters = 0;          // patches of the result made of several of those
    size_t clusteredPatches = 0;  // the patches merged into them
    float coneDegrees = 0.0f;     // the rules the clusters keep (relaxed from the settings where
    float maxExtent = 0.0f;       // the target could not be met otherwise): cone, extent in metres
};

// One planar convex polygon (triangle or quad) of a patch.
struct PatchPolygon {
    std::array<uint32_t, 4> corners{};  // indices into PatchMesh::vertices, counter-clockwise
    uint32_t cornerCount = 3;            // 3 or 4
    uint32_t patch = 0;                  // the patch it belongs to
};

struct Patch {
    std::array<uint32_t, 4> corners{};  // its first polygon: indices into PatchMesh::vertices, counter-clockwise
    uint32_t cornerCount = 3;            // 3 or 4
    uint32_t surface = 0;                // patches of one surface share vertices
    uint32_t material = 0;               // index into Scene::materials
    glm::vec3 centre{0.0f};              // a point on the patch, metres: the area centroid of a single
                                         // polygon, the point of a member nearest the centroid of a group
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit, the side that emits and receives (area-weighted for a group)
    float area = 0.0f;                   // m^2 (the sum over its polygons)
    // A grouped patch (several small input triangles, see mesher.h) has further polygons:
    // PatchMesh::extraPolygons[firstExtra .. firstExtra + extraCount).
    uint32_t firstExtra = 0;
    uint32_t extraCount = 0;

    uint32_t polygonCount() const { return 1 + extraCount; }
};

// What textured materials give each patch (radiosity/mesh/patch_textures.h); empty when no material is
// textured. Untextured patches keep their material's values here too, so the arrays are per patch.
struct PatchTexturing {
    std::vector<glm::vec3> reflectance;      // rho_i: material rho times the base colour texture's mean
    std::vector<glm::vec3> emittedRadiance;  // L_e,i: factor times the emissive texture's mean
    std::vector<uint8_t> textured;           // 1 where the patch's material has a texture
    // Texture coordinates (after KHR_texture_transform) at each polygon corner, for the raster
    // pass: one entry per polygon in polygons() order (a patch's first polygon, then its extras).
    std::vector<std::array<glm::vec2, 4>> baseUv, emissiveUv;
    bool empty() const { return reflectance.empty(); }
};

struct PatchMesh {
    std::vector<glm::vec3> vertices;        // world space; never shared between surfaces
    std::vector<uint32_t> vertexSurface;    // surface of each vertex
    std::vector<Patch> patches;
    std::vector<PatchPolygon> extraPolygons;  // the second and later polygons of grouped patches
    uint32_t surfaceCount = 0;
    size_t degenerateTrianglesDropped = 0;  // zero-area input triangles (never divided by)
    size_t groupedPatches = 0;              // patches made of several small input triangles
    size_t groupedPolygons = 0;             // the polygons in them
    ContactReport contacts;                 // cuts along contacts and hidden patches culled (contacts.h)
    ClusteringReport clustering;            // patches merged across surfaces (clustering.h)
    PatchTexturing texturing;               // per-patch texture means (empty: no textures)

    size_t size() const { return patches.size(); }
    // Polygon k (0 .. polygonCount() - 1) of patch i.
    PatchPolygon polygon(uint32_t i, uint32_t k) const;
    // Every polygon of every patch, in patch order (a patch's first polygon, then its extras).
    std::vector<PatchPolygon> polygons() const;
    // Triangle list (3 indices each) covering every patch, for rasterization.
    std::vector<uint32_t> triangleIndices() const;
    // Patch of each triangle in triangleIndices() order.
    std::vector<uint32_t> trianglePatches() const;
};

}  // namespace luz
