// GPU hemicube form factors (Cohen & Greenberg, "The Hemi-Cube", SIGGRAPH 1985), matching the CPU
// reference (radiosity/form_factors/hemicube_cpu.h): same hemicube placement, frame, faces, cells, back-face
// rule, near plane, guard band and normalised delta form factors.
//
// Batched, one submission per batch of up to 64 hemicubes: (1) a compute pass sets up every
// (hemicube, face, polygon) as the CPU does (a grouped patch is several polygons with one item) (side test, frustum cull, near and guard-band clipping,
// projection, edge functions, inverse-depth plane, in the same float operations) plus a padded
// screen box; (2) a compaction lists, per face and in patch order, the patches it sees, as indirect
// draws; (3) one quad per listed patch is rasterized into that face's viewport of an R32_UINT
// item-buffer atlas with a D32 depth buffer, and the fragment stage applies the CPU's edge test and
// inverse depth at the cell centre, so the rasterizer's sub-pixel snapping plays no part; (4) a
// compute pass adds each cell's delta form factor to its patch's entry of the hemicube's row.
// That is HemicubeRaster::raster. HemicubeRaster::compute (the default) replaces (2) and (3) by a
// compute rasterizer into a visibility buffer (radiosity/form_factors/gpu/hemicube_visibility.h): the same cell
// test, one 64-bit atomicMin of (depth, polygon) per cell, no vertex stage or render pass.
//
// Sums are 32-bit fixed point (2^-31, the delta form factors rounded to add up to exactly 2^31)
// with integer atomics: bitwise reproducible whatever order the device runs them in. On a device
// with IEEE division and no contraction of `precise` arithmetic (lavapipe), every cell goes to
// the CPU's patch, and rows differ from the CPU's by fixed-point vs double summation only (measured
// <= 1e-6 in sum per row). Known departures, none seen in the tests: a polygon's near-plane edge is
// not kept (it reaches the face only for a patch within ~1e-9 of the scene diagonal of the eye);
// the orientation sign is taken from planeD and the winding (robust), where the CPU sums it in
// double (they differ only for a patch seen edge-on to rounding); corners are tracked per edge,
// which assumes convex patches.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <memory>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/progressive_gpu.h"
#include "vk/compute.h"
#include "vk/buffer.h"
#include "vk/handle.h"
#include "vk/image.h"
#include "vk/timer.h"

namespace luz {

namespace vk {
class Context;
}
class HemicubeVisibility;

// The shooter mode's default row cache on the device (shooterRowSource).
constexpr uint64_t kShooterCacheBytes = uint64_t(512) << 20;

// Fraction bits of the rows' 32-bit fixed point for rows that sum to at most `bound`
// (extendedRowBound, specular_paths.h): 31 (units of 2^-31) up to a sum of 2, one bit fewer for
// each doubling above, so no entry or sum wraps; at least 16.
uint32_t rowFixedBits(double bound);

class HemicubeGpu {
public:
    // Keeps references to context and mesh, which must outlive this object. Throws Error on bad
    // settings or patches (as HemicubeCpu does) or when the device cannot hold one hemicube.
    // specular (may be null; over the same mesh): the cells that see mirrors and glass are
    // continued on the device, and the rows are extended form factors, HemicubeCpu's with the
    // same paths (hemicube_specular_gpu.h; the compute rasterizer only: throws luz::Error
    // otherwise; channels() 3 where they tint). In the shooter mode below, each row's specular
    // part is kept apart: in the cache (cachedThrough, cachedChannelThrough) or, without it, the
    // shot's (shotThrough, shotChannelThrough).
    HemicubeGpu(vk::Context& context, const PatchMesh& mesh, HemicubeSettings settings,
                std::shared_ptr<const SpecularPaths> specular = nullptr);
    ~HemicubeGpu();

    // Rows firstPatch .. firstPatch + count - 1 of F, row-major, mesh.size() floats each
    // (rows.size() must be count * mesh.size()). One submission per batch of hemicubes.
    void formFactorRows(uint32_t firstPatch, uint32_t count, std::span<float> rows);

    // The whole N x N matrix, row-major.
    std::vector<float> formFactorMatrix();
    // The same in `channels` channels: 1 as above (where mirrors or glass tint, each entry's
    // specular part is its Rec. 709 luminance), or channels() = 3: channel c's N x N block at
    // c N^2 (FormFactorMatrix's layout), HemicubeCpu::formFactorMatrix's rows.
    std::vector<float> formFactorMatrix(uint32_t channels);
    // 3 where the specular pass's paths tint (SpecularPaths::chromatic): rows differ per channel.
    uint32_t channels() const { return channels_; }
    // The rows' fixed-point unit on the device: 2^-31, or 2^-rowFixedBits where extended rows can
    // sum to 2 or more. Device solvers read the rows with it (RowSource::rowUnit).
    uint32_t fixedBits() const { return fixedBits_; }
    double rowUnit() const { return std::ldexp(1.0, -int(fixedBits_)); }
    // The same left on the device for a solver that reads it in place (jacobi_gpu.h): row-major,
    // fixed point (uint per entry, rowUnit() units, entry k is float(entry) * rowUnit() as
    // formFactorMatrix gives it), with each row's sum (exact, read back: N values) in rowSums if
    // given. The same batched submissions, no copy of the matrix to or from the host.
    vk::Buffer formFactorMatrixOnDevice(std::vector<double>* rowSums = nullptr);

    // One hemicube from an arbitrary view over this mesh's items (HemicubeView: a coarse patch over
    // a mesh of elements, its own elements not drawn), with the cells each item covers before the
    // depth test (HemicubeCpu::formFactorRow's `unoccluded`). One submission. Needs
    // fragmentStoresAndAtomics (throws luz::Error without it).
    void formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded);
    // The same for many views, batchSize() hemicubes per submission: rows and unoccluded hold
    // views.size() x mesh.size() floats, view after view.
    void formFactorRows(std::span<const HemicubeView> views, std::span<float> rows, std::span<float> unoccluded);
    // The same with the rows' specular parts, HemicubeCpu's ExtendedRowParts: through (views x N,
    // or empty) what came through mirrors and glass, throughChannels (views x 3 N, R then G then B
    // per view, where channels() is 3; or empty) the same per channel.
    void formFactorRows(std::span<const HemicubeView> views, std::span<float> rows, std::span<float> unoccluded,
                        std::span<float> through, std::span<float> throughChannels);

    // For progressive refinement on the GPU: records the hemicube of the shooter the GPU chose
    // (shared::ShotState) into the solver's row buffer, and the cells each patch covers before
    // the depth test into its coverage buffer (both fixed point), with no host round trip.
    // Needs fragmentStoresAndAtomics (throws luz::Error without it).
    // Rows are cached on the device (2 x 4 N^2 bytes) while that fits cacheBytes.
    RowSource shooterRowSource(uint64_t cacheBytes = kShooterCacheBytes);
    // The same with patches and elements: this hemicube's mesh is the elements, the shooters are
    // `shooters` (ShotState::shooter indexes them), each placed as HemicubeView places it (its
    // centre and normal, rotation seed its index) with its elements [first[p], first[p + 1]) not
    // drawn. Rows are over the elements (shooters x elements x 8 bytes cached while that fits).
    // shooters must outlive the source's use.
    RowSource shooterRowSource(const PatchMesh& shooters, std::span<const uint32_t> first,
                               uint64_t cacheBytes = kShooterCacheBytes);

    // Shooter mode, with the cache: rasterizes the hemicubes of these shooters batched
    // (batchSize() per submission, as formFactorRows) straight into the device cache, after which
    // the source's shots draw nothing at all. Only shooters listed here may shoot afterwards (list
    // every patch that can ever have unshot power). false (nothing done) without the cache.
    bool fillShooterCache(std::span<const uint32_t> shooters);

    // After fillShooterCache: every shooter's row and coverage (fixed point, shooters x items,
    // row-major), for a solver that reads them in place instead of recording the source; else null.
    const vk::Buffer* cachedRows() const { return allCached_ ? &rowCache_ : nullptr; }
    const vk::Buffer* cachedCoverage() const { return allCached_ ? &coverageCache_ : nullptr; }
    // With mirrors and glass: each cached row's specular part (the same layout), else null.
    const vk::Buffer* cachedThrough() const { return allCached_ && specular_ ? &throughCache_ : nullptr; }
    // With tinting mirrors and glass: each channel's, three planes of shooters x items; else null.
    const vk::Buffer* cachedChannelThrough() const { return allCached_ && channels_ == 3 ? &channelCache_ : nullptr; }
    // Shooter mode without the cache: the specular parts of the hemicube the source's record()
    // made last (the shot's: one row, and three planes of one row each where they tint, fixed
    // point), read in the same submission after a barrier; null without them.
    const vk::Buffer* shotThrough() const { return specular_ && !useCache_ ? &through_ : nullptr; }
    const vk::Buffer* shotChannelThrough() const { return channels_ == 3 && !useCache_ ? &channelThrough_ : nullptr; }
    // Bytes per shooter and item the shooter mode caches: rows, coverage and the specular parts.
    uint32_t cacheBytesPerEntry() const { return specular_ ? (channels_ == 3 ? 24 : 12) : 8; }
    // After fillShooterCache: each shooter's row sum, its view of the surfaces (0 for patches not
    // listed). Reads the cache back (4 N^2 bytes). Throws luz::Error without the cache.
    std::vector<double> cachedRowSums();

    // Per patch, the part of its hemicube that sees the back of a one-sided surface (a surface that
    // hides the sky but is no patch: shared::kHemicubeBackFace), for the hemicubes made so far by
    // formFactorRows(first, count), formFactorMatrix*, and fillShooterCache (0 for the others).
    // Its row sum plus this is the patch's view of the surfaces, as HemicubeCpu's surfaceView.
    std::span<const double> backFaceView() const { return backView_; }
    // With mirrors and glass, for the same hemicubes: what the row sum plus the back-face view
    // misses of the view of the surfaces (what mirrors and glass absorbed, less what the row
    // already holds of it), and the sky seen through them (HemicubeCpu's surfaceView and
    // skyThroughSpecular); empty without the specular pass.
    std::span<const double> specularView() const { return specularView_; }
    std::span<const double> specularSky() const { return specularSky_; }

    // Shooter mode: the hemicubes rasterized so far (with the cache, one per distinct shooter;
    // without it, 0: every shot makes one). Reads the device's flags back (one submission).
    uint64_t shooterHemicubes();

    // Rays the specular pass has cast so far (0 without one; one readback).
    uint64_t specularRays() const;
    // Device memory the specular pass holds: its uploads, the batch's specular parts and, in the
    // shooter mode, their cache (0 without one).
    uint64_t specularBytes() const;

    uint32_t batchSize() const { return batch_; }  // hemicubes per submission
    uint32_t resolution() const { return settings_.resolution; }
    uint32_t submissions() const { return submissions_; }  // so far
    uint32_t batchCapacity() const { return batch_; }

    // Device time of each pass, summed over all submissions so far (zero without timestamps).
    struct StageTimes {
        double setupMs = 0.0, rasterMs = 0.0, specularMs = 0.0, reduceMs = 0.0;
        uint64_t trianglesDrawn = 0;  // by the raster pass (two per patch a face sees)
        uint64_t boxesRasterized = 0;  // by the compute rasterizer (one per patch a face sees)
    };
    HemicubeRaster raster() const { return settings_.raster; }
    // The compute rasterizer's atomics: true one 64-bit pass, false two 32-bit passes.
    bool int64Atomics() const;
    const StageTimes& stageTimes() const { return stageTimes_; }

private:
    void makeRasterPasses();  // the fixed-function path's images, render pass and pipelines
    // matrix: the rows go there (at row firstPatch), else to the host (readback_).
    void recordBatch(VkCommandBuffer cmd, uint32_t firstPatch, uint32_t count, const vk::Buffer* matrix = nullptr);
    // channelMatrix (channels() 3 only): each channel's rows too, channel c's block at c N^2.
    void formFactorBatches(uint32_t firstPatch, uint32_t count, const vk::Buffer* matrix, float* rows,
                           float* channelMatrix = nullptr);
    // Setup, compaction, raster and reduction of `count` hemicubes whose frames are in frames_.
    // indirect: dispatch sizes written on the device (shooter mode), else computed here.
    void recordPasses(VkCommandBuffer cmd, uint32_t count, bool coverage, bool timed, const vk::Buffer* indirect = nullptr);
    // recordPasses with coverage, timed, the coverage zeroed before and ready for transfers after.
    void recordCoveredPasses(VkCommandBuffer cmd, uint32_t count);
    void recordShooter(VkCommandBuffer cmd, const vk::Buffer& state, const vk::Buffer& row, const vk::Buffer& coverage);
    RowSource makeShooterSource(uint32_t shooters, uint64_t cacheBytes);
    void writeFrames(std::span<const HemicubeView> views);  // frames_[0 ..] from views
    void addStageTimes();  // the timer's scopes of the submission just made, by name

    vk::Context& context_;
    const PatchMesh& mesh_;
    HemicubeSettings settings_;
    std::shared_ptr<const SpecularPaths> specular_;
    float eyeOffset_ = 0.0f, planeEpsilon_ = 0.0f;
    uint32_t fixedBits_ = 31;  // rowFixedBits of the paths' bound (shared::kHemicubeFixedBits without them)
    float nearPlane_ = 0.0f;
    float depthScale_ = 0.0f;  // a power of two <= nearPlane_ / 2: inverse depth times it is in (0, 1)
    uint32_t batch_ = 1;
    uint32_t submissions_ = 0;
    StageTimes stageTimes_;
    vk::GpuTimer timer_;

    uint32_t polygonCount_ = 0;  // what each hemicube draws (HemicubeCpu::drawPolygons)
    vk::Buffer patches_;   // shared::HemicubePatch per polygon drawn
    vk::Buffer patchFrames_;  // shared::HemicubePatch per patch (centre, normal): the shooter's frame
    vk::Buffer frames_;    // shared::HemicubeFrame per hemicube of a batch (host-written)
    vk::Buffer setups_;    // shared::HemicubeSetup per (hemicube, face, patch) of a batch
    vk::Buffer seen_;      // per (hemicube, face, patch): seen flags, then the list of patches seen
    vk::Buffer draws_;     // VkDrawIndexedIndirectCommand per (hemicube, face) of a batch
    vk::Buffer indices_;   // one quad (4 vertices, 6 indices) per patch
    vk::Buffer delta_;     // fixed-point delta form factors, CPU cell order
    // The back-face views of the batch just made (rows_ after its rows) into backReadback_, and its
    // barrier for the host.
    void recordBackViewCopy(VkCommandBuffer cmd, uint32_t count);

    vk::Buffer rows_;      // batch x patches fixed-point sums (device), then batch back-face views
    vk::Buffer backReadback_;  // host copy of a batch's back-face views
    std::vector<double> backView_;  // per patch (backFaceView)
    std::vector<double> specularView_, specularSky_;  // per patch (specularView, specularSky)
    // Hemicube h of a batch of `count` just read back: its tail (kHemicubeRowTail) for `patch`.
    void readTail(uint32_t h, uint32_t count, uint32_t patch);
    vk::Buffer readback_;  // host copy of rows_
    vk::Buffer drawsReadback_;  // host copy of draws_ (for the triangle count)
    vk::Buffer coverage_;  // per patch: fixed-point cells covered before the depth test (shooter mode)
    vk::Buffer coverageReadback_;  // host copy of coverage_ (formFactorRow from a view)
    std::unique_ptr<vk::ComputeKernel> shooterKernel_, cacheKernel_;
    VkDescriptorSet cacheSet_ = VK_NULL_HANDLE;
    VkBuffer cacheRow_ = VK_NULL_HANDLE;           // the solver buffers the cache set was made for
    bool useCache_ = false;
    uint32_t shooterCount_ = 1;  // shooter mode: the patches the rows are shot from
    bool allCached_ = false;     // shooter mode: fillShooterCache made every row a shot can need
    uint64_t filled_ = 0;        // hemicubes fillShooterCache made
    vk::Buffer cached_, rowCache_, coverageCache_;  // per patch flag; patches x patches rows
    vk::Buffer through_, throughCache_;  // with a specular pass: the batch's and the cache's specular parts
    uint32_t channels_ = 1;
    // Tinting paths: each channel's specular parts (3 x batch x N), and host copies of a batch's.
    vk::Buffer channelThrough_, throughReadback_, channelReadback_, channelCache_;
    vk::Buffer indirect_;  // shooter mode: the passes' dispatch sizes (see kHemicubeIndirect*)
    VkDescriptorSet shooterSet_ = VK_NULL_HANDLE;
    VkBuffer shooterState_ = VK_NULL_HANDLE;
    vk::Image atlas_, depth_;
    vk::RenderPass renderPass_;
    vk::Framebuffer framebuffer_;
    vk::DescriptorSetLayout geometrySetLayout_, reduceSetLayout_;
    vk::DescriptorPool descriptorPool_;
    VkDescriptorSet geometrySet_ = VK_NULL_HANDLE, reduceSet_ = VK_NULL_HANDLE;  // freed with the pool
    vk::PipelineLayout setupLayout_;
    vk::Pipeline setupPipeline_, compactPipeline_;
    vk::PipelineLayout rasterLayout_;
    vk::Pipeline rasterPipeline_;
    vk::PipelineLayout reduceLayout_;
    vk::Pipeline reducePipeline_;
    std::unique_ptr<HemicubeVisibility> visibility_;  // the compute rasterizer (HemicubeRaster::compute)
};

}  // namespace luz
