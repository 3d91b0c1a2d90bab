// CPU reference of hemicube form factors (Cohen & Greenberg, "The Hemi-Cube", SIGGRAPH 1985).
//
// Row i of the form-factor matrix is found by placing a hemicube just above patch i's centre,
// z-buffering every other patch into its five faces and summing the delta form factors of the
// cells each patch wins. Back faces (a patch seen from behind) occlude but receive nothing.
// A grouped patch (several polygons) is drawn polygon by polygon under its one patch id, each
// polygon with its own plane for the back-face and depth tests; a patch never sees its own polygons.
// With SpecularPaths (specular_paths.h), the cells that see a mirror or glass are continued as rays
// through it: the rows are extended form factors (Sillion & Puech 1989).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/form_factors/specular_paths.h"

namespace luz {

// Where a hemicube stands and what it must not draw: a patch's own frame and its own polygons,
// or, for patches and elements (radiosity/elements/elements.h, Cohen, Greenberg, Immel & Brock 1986), a
// coarse patch's frame over a mesh of finer elements, skipping the patch's own elements.
struct HemicubeView {
    glm::vec3 centre{0.0f};              // the eye is centre + normal * eyeOffset()
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit
    uint32_t rotationSeed = 0;           // the frame's random rotation (the sending patch's index)
    uint32_t skipFirst = 0, skipCount = 1;  // items [skipFirst, skipFirst + skipCount) are not drawn
};

// How the GPU hemicube (radiosity/form_factors/gpu/hemicube_gpu.h) rasterizes its faces: `compute`, a compute
// shader into a visibility buffer (radiosity/form_factors/gpu/hemicube_visibility.h), or `raster`, the
// fixed-function pipeline into an item buffer. Same cells either way; the CPU reference ignores it.
enum class HemicubeRaster { compute, raster };
const char* hemicubeRasterName(HemicubeRaster raster);

struct HemicubeSettings {
    uint32_t resolution = 128;     // cells across the top face; even, 8 ... 4096
    // Eye offset along the normal, times the scene's bounding diagonal; capped at 1e-3 of the
    // smallest patch's size (so a gap between small patches, 1e-4 m between 1 cm plates in a
    // 10 m room, is not jumped over) and floored at 16 float32 ulps of the largest coordinate
    // (so coplanar neighbours stay below the horizon despite rounding). See eyeOffset().
    float offsetFraction = 1e-5f;
    // GPU only. Measured faster on lavapipe: compute (docs/gpu_radiosity.md).
    HemicubeRaster raster = HemicubeRaster::compute;
    // GPU compute rasterizer only: one 64-bit atomic per cell where the device has them; false
    // forces the two 32-bit passes that devices without them take (so both stay tested).
    bool int64Atomics = true;
};

// What a row's cells did beyond the plain hemicube, where specular paths are followed.
struct ExtendedRowParts {
    std::span<float> throughSpecular;  // per patch: the part of row[j] that came through specular surfaces
    // The same per channel, R then G then B (3 x the patches; or empty): where the surfaces tint
    // (HemicubeCpu::channels() 3), row[j] holds their luminance and these the three channels.
    std::span<float> throughSpecularChannels;
    double surfaceView = 0.0;          // 1 - the sky's share: the row's sum plus what specular surfaces absorbed
    double skyThroughSpecular = 0.0;   // of the sky's share, what left through mirrors and glass
    uint64_t rays = 0;                 // rays cast through specular surfaces
};

class HemicubeCpu {
public:
    // Keeps a reference to mesh, which must outlive this object. Throws Error on bad settings
    // or a patch with a corner count other than 3 or 4 or a corner index out of range.
    // specular (may be null): over the same mesh; its cells are then continued (extended rows).
    HemicubeCpu(const PatchMesh& mesh, HemicubeSettings settings,
                std::shared_ptr<const SpecularPaths> specular = nullptr);

    // Row `patch` of F: row[j] = F_patch,j for every patch j (row[patch] = 0; the sum is <= 1,
    // the rest went to back faces or out of the scene). row.size() must equal mesh.size().
    // Thread-safe and deterministic.
    void formFactorRow(uint32_t patch, std::span<float> row) const;
    // The same row, plus unoccluded[j]: the delta form factors of every cell patch j covers
    // before the depth test (what F_ij would be with nothing in between, at the same cells).
    // row[j] / unoccluded[j] is then the visible fraction with the cell aliasing cancelled.
    void formFactorRow(uint32_t patch, std::span<float> row, std::span<float> unoccluded) const;

    // The same rows from an arbitrary view over this mesh's items (row and unoccluded: mesh.size()).
    void formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded) const;
    // The same with the extended parts (parts.throughSpecular: mesh.size(), or empty).
    void formFactorRow(uint32_t patch, std::span<float> row, std::span<float> unoccluded, ExtendedRowParts& parts) const;
    void formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded,
                       ExtendedRowParts& parts) const;

    // The whole N x N matrix, row-major, rows computed in parallel with TBB. Each row is computed
    // by one thread in a fixed order, so the result is bitwise independent of the thread count.
    // surfaceView (may be null): each row's ExtendedRowParts::surfaceView (its row sum without
    // specular surfaces), for the sky's share (sky_light.h).
    // Row `patch` in each of channels() channels: rows[c] for c < channels() (each mesh.size();
    // with one channel, rows[0] alone, the row above). Thread-safe and deterministic.
    void formFactorRow(uint32_t patch, std::array<std::span<float>, 3> rows) const;

    // channels: 1, or channels() (3 where mirrors or glass tint: channel c's N x N block at c N^2,
    // FormFactorMatrix's layout); 1 on a tinting scene gives the luminance of the three.
    // specularSky (may be null): each row's ExtendedRowParts::skyThroughSpecular.
    std::vector<float> formFactorMatrix(std::vector<double>* surfaceView = nullptr, uint32_t channels = 1,
                                        std::vector<double>* specularSky = nullptr) const;
    // 3 where a specular surface tints what it passes on (SpecularPaths::chromatic): rows differ
    // per channel; else 1.
    uint32_t channels() const;

    // Normalised delta form factors of one face (row-major, j * width + i: top face N x N, sides
    // N x N/2), scaled so that all five faces together sum to exactly 1.
    std::span<const double> deltaFormFactors(uint32_t face) const;
    // Sum of the unnormalised delta form factors over the whole hemicube (-> 1 as N grows).
    double unnormalisedSum() const { return unnormalisedSum_; }

    // A polygon as drawn: its patch's normal and centre for a single-polygon patch (so those rows
    // are exactly what they were before grouping existed), its own plane for a group's members.
    struct DrawPolygon {
        std::array<uint32_t, 4> corners;
        uint32_t cornerCount;
        uint32_t patch;
        glm::vec3 normal;
        glm::vec3 point;  // on its plane
    };
    // What every hemicube draws, in drawing order (the GPU hemicube uploads the same list).
    const std::vector<DrawPolygon>& drawPolygons() const { return polygons_; }

    uint32_t resolution() const { return settings_.resolution; }
    float eyeOffset() const { return eyeOffset_; }  // metres
    // A polygon whose plane passes nearer the eye than this (4 ulps of the largest coordinate)
    // is not drawn: its side is rounding noise there (hemicube_cpu.cpp).
    float planeEpsilon() const { return planeEpsilon_; }
    // Null when cells are not continued (no specular patch, or none asked for).
    const SpecularPaths* specularPaths() const { return specular_.get(); }

private:
    struct Scratch;
    Scratch makeScratch() const;
    void computeRow(uint32_t patch, std::span<float> row, Scratch& scratch) const;
    void computeRow(const HemicubeView& view, std::span<float> row, Scratch& scratch) const;
    // computeRow into rows[0], then, where the rows have three channels, each channel's own.
    void computeChannelRows(uint32_t patch, std::array<std::span<float>, 3> rows, Scratch& scratch) const;
    // Sums the cells' delta form factors into row (continuing specular cells) after the z-buffer.
    void gatherCells(const glm::vec3& eye, const glm::vec3 frame[3], std::span<float> row, Scratch& s) const;

    const PatchMesh& mesh_;
    std::shared_ptr<const SpecularPaths> specular_;
    std::vector<DrawPolygon> polygons_;
    HemicubeSettings settings_;
    float eyeOffset_ = 0.0f;
    float planeEpsilon_ = 0.0f;
    float nearPlane_ = 0.0f;
    uint32_t faceOffset_[6] = {};  // first cell of each face in the per-cell arrays; [5] = total
    std::vector<float> cellA_[5];  // first face coordinate of each cell column (padded: kNarrowSpan more)
    std::vector<float> cellB_[5];  // second face coordinate of each cell row
    std::vector<double> deltaFormFactors_;  // normalised, all faces
    // Per cell row of each face, the running sum of its delta form factors, one entry more than
    // cells (row r of a face w cells wide from rowPrefix_[prefixOffset_[f] + r (w + 1)]): a span's
    // unoccluded coverage in one subtraction.
    std::vector<double> rowPrefix_;
    uint32_t prefixOffset_[5] = {};  // first entry of each face in rowPrefix_
    double unnormalisedSum_ = 0.0;
};

}  // namespace luz
