// Receiver factors for progressive refinement from a CPU hemicube, one row at a time as shots
// need them, or every row at once with the column bound (shot_balance.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/shooting/shot_balance.h"
#include "radiosity/solve/solvers.h"

namespace luz {

// Receiver factors for progressive refinement (shooting.h) from a CPU hemicube: row[j] = F_ji for
// shooter i, in hemicube.channels() channels (rows of channels x mesh.size(), channel c's at
// [c n, (c + 1) n); ProgressiveOptions::channels). Thread-safe; mesh and hemicube must outlive the
// function. segmentClear: the fallback's optional segment test (shooting.h, sceneSegmentTest in
// contacts.h). Throws luz::Error on a row of another size.
FormFactorRowFn shootingRowFn(const PatchMesh& mesh, const HemicubeCpu& hemicube, SegmentClearFn segmentClear = {});

// One shooter's receiver factors (out[j] = F_ji; hemicube.channels() x mesh.size() of them) with
// the extended part from hemicube's specular paths given by reciprocity (shooting.h,
// addSpecularShot), per channel where they tint; hemicubeRow and coverage: scratch of
// mesh.size(); view: the shooter's view of the surfaces (ExtendedRowParts::surfaceView).
void extendedShootingRow(const PatchMesh& mesh, const HemicubeCpu& hemicube, uint32_t patch,
                         const SegmentClearFn& segmentClear, std::span<float> hemicubeRow, std::span<float> coverage,
                         std::span<float> out, double& view, double* specularSky = nullptr);

// Every shooter's receiver factors made a batch at a time (luz view makes them between frames),
// then the column bound on their direct parts (shot_balance.h) and the parts through mirrors and
// glass added. The rows are channels x n each, one after another (ProgressiveOptions::channels).
// mesh and hemicube must outlive it. canShoot (empty: all): patches whose rows are made; the
// others' rows are 0 (they never shoot), but their view is measured.
class ShootingRowsBuilder {
public:
    ShootingRowsBuilder(const PatchMesh& mesh, const HemicubeCpu& hemicube, SegmentClearFn segmentClear = {},
                        std::vector<uint8_t> canShoot = {});
    // Makes rows [begin, end) (in parallel); every row once, in any order, before finish().
    void make(size_t begin, size_t end);
    size_t size() const { return n_; }
    // The column bound, then the specular parts; returns what the bound did.
    ShotBalance finish();
    std::vector<float>& rows() { return rows_; }
    std::vector<double>& view() { return view_; }          // each row's view of the surfaces
    std::vector<double>& specularSky() { return specularSky_; }  // each row's sky through mirrors and glass

private:
    const PatchMesh& mesh_;
    const HemicubeCpu& hemicube_;
    SegmentClearFn segmentClear_;
    std::vector<uint8_t> canShoot_;
    size_t n_, rowSize_, specularSize_, channelSize_;
    std::vector<float> rows_, through_;  // through: what came through mirrors and glass, until finish()
    std::vector<double> view_, specularSky_;
};

// Every row of receiver factors at once (rows of channels x n one after another, made in
// parallel), and each patch's view of the surfaces, its hemicube row sum, into `view`;
// specularSky (may be null): each row's sky through mirrors and glass. The direct parts are
// balanced (shot_balance.h: no receiver gathers more than its hemisphere) before the parts
// through mirrors and glass are added; balance (may be null) gets what that did. canShoot (empty:
// all): patches whose rows are made; the others' rows are 0 (they never shoot).
std::vector<float> shootingRows(const PatchMesh& mesh, const HemicubeCpu& hemicube, const SegmentClearFn& segmentClear,
                                std::vector<double>& view, std::vector<double>* specularSky = nullptr,
                                ShotBalance* balance = nullptr, std::span<const uint8_t> canShoot = {});
// The memory shootingRows takes while it runs: the rows, and what came through mirrors and glass.
uint64_t shootingRowsBytes(const HemicubeCpu& hemicube, size_t n);

}  // namespace luz
