// Extended form factors: hemicube cells that see an ideal specular surface continued as rays
// through it (Wallace, Cohen & Greenberg, "A two-pass solution to the rendering equation",
// SIGGRAPH 1987; Sillion & Puech, "A general two-pass method integrating specular and diffuse
// reflection", SIGGRAPH 1989). A cell's delta form factor, weighted by the k_r / k_t of every
// mirror and glass surface its ray meets (CONVENTIONS.md's table; Fresnel for dielectrics), lands
// on the diffuse patch the ray finally hits, so F_ij holds every path from i to j through ideal
// specular surfaces, and a specular surface with no diffuse part holds no radiosity of its own.
//
// Factors are per channel where a surface tints what it passes on (a gold mirror, green glass:
// k_r or k_t not grey, chromatic()): a path lands with its product of k's per channel, and F has
// three channels (radiosity/solve/problem.h, FormFactorMatrix::channels), each the plain hemicube's
// part plus that channel's paths. Where every specular surface is grey, one channel serves all
// three, exactly. The ray pass's --max-depth and --min-weight (max channel of the product) cut the
// tree the same way.
// Rays go through a BVH of the patch mesh (not the hemicube's depth: its precision is a cell's, not
// a ray's) and reflect and refract about the glTF NORMALs interpolated over the triangle hit where
// its mesh has them (raytrace/shading_normals.h, Phong 1975), with the ray pass's guard against
// rays through the geometric surface (shared/ray_math.h's raySpecularNormal), else about its flat
// normal: curved mirrors and glass focus light as the surfaces they approximate.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/shading_normals.h"
#include "scene/scene.h"

namespace luz {

class RayCaster;
struct Ray;

struct SpecularPathOptions {
    uint32_t maxDepth = 5;    // specular bounces a cell's ray may take (0: mirrors absorb, as before)
    float minWeight = 0.01f;  // a branch whose product of k's (max channel) falls below is cut
    // Side of the square block of hemicube cells one ray stands for where every cell of the block
    // shows the same specular item (HemicubeCpu::gatherCells); 1: a ray per cell.
    uint32_t blockCells = 2;
};

// Where a branch of a ray ends on a diffuse patch (its front side).
struct SpecularLanding {
    uint32_t patch = 0;
    glm::vec3 weight{1.0f};  // the product of the k_r and k_t met, per channel
    uint32_t depth = 0;      // specular bounces before it (0: the ray's first hit)
    bool nonPlanar = false;  // one of them was off glass or a curved mirror (not a flat mirror)
    float distance = 0.0f;   // along the path from the ray's origin, metres
};

// Rec. 709 luminance, 0.2126 R + 0.7152 G + 0.0722 B: one number for a path's three channels where
// one is wanted (the sky's share of a cell; the scalar rows of a scene whose mirrors tint).
inline double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// The deepest tree followed (a cell's pending branches fit a fixed stack).
constexpr uint32_t kMaxSpecularDepth = 64;

class SpecularPaths {
public:
    // Builds a BVH over the mesh's polygons. mesh and scene must outlive this object. Throws
    // luz::Error when options.maxDepth exceeds kMaxSpecularDepth or minWeight is not in [0, 1].
    SpecularPaths(const Scene& scene, const PatchMesh& mesh, SpecularPathOptions options);
    ~SpecularPaths();

    // Whether any patch is specular (k_r or k_t > 0): without one, rows are exactly the hemicube's.
    bool any() const { return any_; }
    // Whether a specular patch tints what it passes on (k_r or k_t differ between channels): its
    // paths' factors then differ per channel.
    bool chromatic() const { return chromatic_; }
    // Patch p reflects or transmits specularly: its cells are continued as rays.
    bool specular(uint32_t p) const { return specular_[p] != 0; }
    // Patch p also has radiosity of its own (a diffuse part or emission): its cells count for it too.
    bool keepsOwnCells(uint32_t p) const { return ownCells_[p] != 0; }
    // extendedRowBound of these paths' scene and options: the most a row (or an entry) can sum to.
    double rowBound() const { return rowBound_; }
    // Patch p transmits (smooth glass): light passes its back face too.
    bool transmits(uint32_t p) const { return transmits_[p] != 0; }
    // Triangle t (of mesh.triangleIndices()) is specular and not a flat mirror: glass, or a mirror
    // bent by its NORMALs (SpecularLanding::nonPlanar's surfaces).
    bool nonPlanar(uint32_t t) const {
        const uint32_t p = trianglePatch_[t];
        return specular(p) && (transmits(p) || shading_.smooth(t));
    }

    // Follows the ray eye + t dir (a cell's centre direction) through specular surfaces, adding
    // weight * dff to deposit[j] per channel for each diffuse patch j a branch ends on (its front
    // side; an empty deposit: only the sky's share is wanted). Returns the part that left the
    // scene (the sky's share of the cell; Rec. 709 luminance of the channels, as the sky's
    // visibility is one number a patch); the rest of dff was absorbed by specular or back faces or
    // cut by depth or weight. rays: incremented per ray cast. throughSpecular (may be null): adds
    // the part of the return that left after one specular bounce or more (the sky seen in a
    // mirror or through glass, which --direct pixel's sky rays do not follow). cellCounted: the
    // cell's own patch keeps its cells (a mirror that is also diffuse or emits) and the row counts
    // the cell for it already, so the walk's first landing (depth 0, that patch) adds nothing:
    // only what its reflection and transmission pass on goes further.
    double followCell(const glm::vec3& eye, const glm::vec3& dir, double dff, std::span<glm::dvec3> deposit,
                      uint64_t& rays, double* throughSpecular = nullptr, bool cellCounted = false) const;

    // Follows a light ray from `origin` along `dir` through specular surfaces per channel, calling
    // `land` for each diffuse patch a branch reaches (its front; the first hit too, at depth 0).
    // The punctual lights' caustics (raytrace/light/specular/caustic_light.h).
    void followLight(const glm::vec3& origin, const glm::vec3& dir,
                     const std::function<void(const SpecularLanding&)>& land, uint64_t& rays) const;

    const SpecularPathOptions& options() const { return options_; }
    // Triangles of the path soup that reflect and refract about interpolated NORMALs.
    bool hasShadingNormals() const { return !shading_.empty(); }
    // What the device twin uploads (hemicube_specular_gpu.h): the path soup and its BVH, each
    // soup triangle's patch, their shading normals, the ray origins' offset scale.
    const RayCaster& caster() const { return *caster_; }
    std::span<const uint32_t> trianglePatches() const { return trianglePatch_; }
    const ShadingNormalTable& shadingNormals() const { return shading_; }
    float offsetScale() const { return offsetScale_; }
    const Scene& scene() const { return scene_; }
    const PatchMesh& mesh() const { return mesh_; }

private:
    // The tree of one ray, depth first: land(SpecularLanding) at each diffuse front it meets,
    // escape(weight, depth) for each branch that leaves the scene.
    template <class Land, class Escape>
    void walk(const Ray& ray, Land&& land, Escape&& escape, uint64_t& rays) const;

    const Scene& scene_;
    const PatchMesh& mesh_;
    SpecularPathOptions options_;
    std::unique_ptr<RayCaster> caster_;
    std::vector<uint32_t> trianglePatch_;
    std::vector<uint8_t> specular_, ownCells_, transmits_;
    ShadingNormalTable shading_;  // per triangle of caster_'s soup; empty: every triangle flat
    float offsetScale_ = 1.0f;
    bool any_ = false;
    bool chromatic_ = false;
    double rowBound_ = 1.0;
};

// SpecularPaths for a scene and mesh when the scene has a specular material and maxDepth > 0;
// null otherwise (the rows are then the plain hemicube's).
std::shared_ptr<const SpecularPaths> makeSpecularPaths(const Scene& scene, const PatchMesh& mesh,
                                                       SpecularPathOptions options);

// Whether any material of the scene is ideal specular (mirror or smooth glass).
bool sceneHasSpecular(const Scene& scene);
// Whether a specular material tints what it passes on: its k_r, or its glass's tint, differs
// between channels (SpecularPaths::chromatic of a mesh that uses it).
bool specularTints(const Material& m);
bool sceneSpecularTints(const Scene& scene);

// The most an extended row's sum (and so any of its entries) can reach. A cell that sees a pure
// mirror or pane deposits its delta form factor at most once (the branches' weights at a split
// add up to at most what reached it), so plain and pure-specular rows stay within 1. A surface
// that is a mirror and diffuse (or emits) keeps the cell and passes light on: two facing ones
// deposit the same cell again and again (d (1 + k + k^2 + ...)): two smooth metallic-0.85 plates
// 2 cm apart give entries of 3.0 and row sums of 5.8 (bound 6.6). Bound: sum over the levels the
// cuts keep (--max-depth, --min-weight) of k^n, k the largest weight such a surface passes on.
// The device's fixed point (HemicubeGpu, rowFixedBits) and the shots' cap (addSpecularShot) take it.
double extendedRowBound(const Scene& scene, const SpecularPathOptions& options);
// The most such a surface (specular and diffuse or emitting) sends back into the scene of what
// reaches it, its diffuse rho plus what it passes on, in any channel; 0 without one. The radiosity's
// physical bound takes it with extendedRowBound (physical_bounds.h, PassingSurfaces).
double passingAlbedo(const Scene& scene);

}  // namespace luz
