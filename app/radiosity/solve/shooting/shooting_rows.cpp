// Receiver factors for progressive refinement from a CPU hemicube (see shooting_rows.h).
#include "radiosity/solve/shooting/shooting_rows.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/form_factors/specular_paths.h"

namespace luz {

FormFactorRowFn shootingRowFn(const PatchMesh& mesh, const HemicubeCpu& hemicube, SegmentClearFn segmentClear) {
    return [&mesh, &hemicube, segmentClear](uint32_t patch, std::span<float> row) {
        if (row.size() != hemicube.channels() * mesh.size())
            throw Error(strf("receiver factors: a row of %zu for %u channels of %zu patches", row.size(),
                             hemicube.channels(), mesh.size()));
        std::vector<float> hemicubeRow(mesh.size()), coverage(mesh.size());
        if (!hemicube.specularPaths()) {
            hemicube.formFactorRow(patch, hemicubeRow, coverage);
            shootingFactors(mesh, patch, hemicubeRow, coverage, row, segmentClear);
            return;
        }
        double view = 0.0;
        extendedShootingRow(mesh, hemicube, patch, segmentClear, hemicubeRow, coverage, row, view);
    };
}

namespace {

// extendedShootingRow's direct part into out.first(n); what came through mirrors and glass into
// throughSpecular (n, or empty where the hemicube has no specular paths) and throughChannels (3 n
// where they tint, else empty).
void directShootingRow(const PatchMesh& mesh, const HemicubeCpu& hemicube, uint32_t patch,
                       const SegmentClearFn& segmentClear, std::span<float> hemicubeRow, std::span<float> coverage,
                       std::span<float> throughSpecular, std::span<float> throughChannels, std::span<float> out,
                       double& view, double* specularSky) {
    const size_t n = mesh.size();
    ExtendedRowParts parts{throughSpecular, throughChannels};
    hemicube.formFactorRow(patch, hemicubeRow, coverage, parts);
    view = parts.surfaceView;
    if (specularSky) *specularSky = parts.skyThroughSpecular;
    // The direct part takes the closed forms (shooting.h), the same in every channel; what came
    // through mirrors and glass, reciprocity, per channel where they tint.
    for (size_t j = 0; j < throughSpecular.size(); ++j) hemicubeRow[j] -= throughSpecular[j];
    shootingFactors(mesh, patch, hemicubeRow, coverage, out.first(n), segmentClear);
}

double specularRowBound(const HemicubeCpu& hemicube) {
    return hemicube.specularPaths() ? hemicube.specularPaths()->rowBound() : 1.0;
}

}  // namespace

void extendedShootingRow(const PatchMesh& mesh, const HemicubeCpu& hemicube, uint32_t patch,
                         const SegmentClearFn& segmentClear, std::span<float> hemicubeRow, std::span<float> coverage,
                         std::span<float> out, double& view, double* specularSky) {
    const size_t n = mesh.size();
    std::vector<float> throughSpecular(hemicube.specularPaths() ? n : 0), throughChannels(hemicube.channels() == 3 ? 3 * n : 0);
    directShootingRow(mesh, hemicube, patch, segmentClear, hemicubeRow, coverage, throughSpecular, throughChannels, out,
                      view, specularSky);
    addSpecularShots(mesh.patches[patch].area, mesh, throughSpecular, throughChannels, out, specularRowBound(hemicube));
}

uint64_t shootingRowsBytes(const HemicubeCpu& hemicube, size_t n) {
    const uint64_t through = (hemicube.specularPaths() ? 1 : 0) + (hemicube.channels() == 3 ? 3 : 0);
    return uint64_t(n) * n * (hemicube.channels() + through) * sizeof(float);
}

ShootingRowsBuilder::ShootingRowsBuilder(const PatchMesh& mesh, const HemicubeCpu& hemicube, SegmentClearFn segmentClear,
                                         std::vector<uint8_t> canShoot)
    : mesh_(mesh),
      hemicube_(hemicube),
      segmentClear_(std::move(segmentClear)),
      canShoot_(std::move(canShoot)),
      n_(mesh.size()),
      rowSize_(hemicube.channels() * n_),
      specularSize_(hemicube.specularPaths() ? n_ : 0),
      channelSize_(hemicube.channels() == 3 ? 3 * n_ : 0),
      rows_(n_ * rowSize_),
      through_(n_ * (specularSize_ + channelSize_)),
      view_(n_, 0.0),
      specularSky_(n_, 0.0) {}

void ShootingRowsBuilder::make(size_t begin, size_t end) {
    const size_t throughSize = specularSize_ + channelSize_;
    tbb::parallel_for(begin, std::min(end, n_), [&](size_t i) {
        std::vector<float> hemicubeRow(n_), coverage(n_);
        const std::span<float> t = std::span(through_).subspan(i * throughSize, throughSize);
        const std::span<float> row = std::span(rows_).subspan(i * rowSize_, rowSize_);
        directShootingRow(mesh_, hemicube_, uint32_t(i), segmentClear_, hemicubeRow, coverage, t.first(specularSize_),
                          t.subspan(specularSize_), row, view_[i], &specularSky_[i]);
        if (!canShoot_.empty() && !canShoot_[i]) {
            // Never shoots: no row (as on the device), but its view for the sky.
            std::fill(row.begin(), row.end(), 0.0f);
            std::fill(t.begin(), t.end(), 0.0f);
        }
    });
}

ShotBalance ShootingRowsBuilder::finish() {
    const ShotBalance b = balanceShots(mesh_, rows_, rowSize_);
    const size_t throughSize = specularSize_ + channelSize_;
    if (throughSize > 0)
        tbb::parallel_for(size_t(0), n_, [&](size_t i) {
            const std::span<float> t = std::span(through_).subspan(i * throughSize, throughSize);
            addSpecularShots(mesh_.patches[i].area, mesh_, t.first(specularSize_), t.subspan(specularSize_),
                             std::span(rows_).subspan(i * rowSize_, rowSize_), specularRowBound(hemicube_));
        });
    std::vector<float>().swap(through_);
    return b;
}

std::vector<float> shootingRows(const PatchMesh& mesh, const HemicubeCpu& hemicube, const SegmentClearFn& segmentClear,
                                std::vector<double>& view, std::vector<double>* specularSky, ShotBalance* balance,
                                std::span<const uint8_t> canShoot) {
    ShootingRowsBuilder builder(mesh, hemicube, segmentClear, std::vector<uint8_t>(canShoot.begin(), canShoot.end()));
    builder.make(0, mesh.size());
    const ShotBalance b = builder.finish();
    if (balance) *balance = b;
    view = std::move(builder.view());
    if (specularSky) *specularSky = std::move(builder.specularSky());
    return std::move(builder.rows());
}

}  // namespace luz
