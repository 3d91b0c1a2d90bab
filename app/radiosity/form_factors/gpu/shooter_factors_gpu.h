// Every shooter's receiver factors at once, on the device (shaders/progressive_factors.comp), for
// progressive refinement where every shooter's hemicube row is in the device cache
// (HemicubeGpu::fillShooterCache). A shot's factors F_ji (radiosity/solve/shooting/shooting.h: closed form from
// the receiver times the hemicube's visibility, Baum, Rushmeier & Winget 1989, scaled so the row
// delivers what the shooter's hemicube sees, then capped) depend on geometry only, so they are
// made once per shooter instead of once per shot, and the shots read them in place
// (progressive_shoot.comp, element_shooter_gpu.cpp): no factor pass, sum or barrier per shot.
#pragma once

#include <cstdint>
#include <span>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/shooting/shot_balance.h"
#include "vk/buffer.h"

namespace luz {

namespace vk {
class Context;
}

struct ShooterFactorsGpu {
    vk::Buffer factors;  // float[shooters x receivers]: row s holds F_js of shooter s's shots
    vk::Buffer landing;  // float[shooters]: each shooter's landing fraction (ambient.h)
};

// The bytes the factors take; callers fall back to per-shot factors where this exceeds their budget.
inline uint64_t shooterFactorBytes(uint64_t shooters, uint64_t receivers, uint64_t channels = 1) {
    return 4 * channels * shooters * receivers + 4 * shooters;
}

// shooters, receivers: shared::PatchGpu; polygons: both's shared::PolygonGpu; rows, coverage: the
// device cache (fixed point, shooters x receivers); first: uint[shooters + 1], the shooters' own
// elements (elements: true), else any buffer (each shooter skips itself). rowUnit: the rows'
// fixed-point unit (RowSource::rowUnit); specularCap: RowSource::specularCap. through (may be null):
// each cached row's specular part (HemicubeGpu::cachedThrough), given by reciprocity;
// channelThrough (may be null, with through): each channel's (three planes), and the factors are
// then three planes of shooters x receivers, R, G, B. balance (patches only; may be null: none):
// no receiver gathers more than its hemisphere (shot_balance.h), the column bound on the direct
// parts before the specular parts are added, and what it did; canShoot: balanceShotsGpu's. mesh
// (patches, shooters == receivers; may be null): on a CPU device (lavapipe) whose loop limit the
// factors of its clustered shooters would pass, they are made on the host from the cached rows
// (shooter_factors_gpu.cpp says why). Bounded submissions; adds their
// device time to *gpuMs if given.
ShooterFactorsGpu makeShooterFactors(vk::Context& context, const vk::Buffer& shooters, uint32_t shooterCount,
                                     const vk::Buffer& receivers, uint32_t receiverCount, const vk::Buffer& polygons,
                                     const vk::Buffer& rows, const vk::Buffer& coverage, const vk::Buffer& first,
                                     bool elements, float rowUnit, float specularCap, double* gpuMs = nullptr,
                                     const vk::Buffer* through = nullptr,
                                     const vk::Buffer* channelThrough = nullptr, ShotBalance* balance = nullptr,
                                     std::span<const uint8_t> canShoot = {}, const PatchMesh* mesh = nullptr);

// balanceShots (shot_balance.h) on the device: factors float[n x n], row s shooter s's F_js;
// patches: shared::PatchGpu[n]; canShoot (empty: all): rows of the others are set to 0 first
// (patches that neither emit nor reflect never shoot, and the cache holds no row for them).
// Bounded submissions, the stop test on the device.
ShotBalance balanceShotsGpu(vk::Context& context, const vk::Buffer& patches, uint32_t n, const vk::Buffer& factors,
                            std::span<const uint8_t> canShoot = {});

}  // namespace luz
