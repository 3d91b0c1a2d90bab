// Receiver factors of elements for shots from patches, on CPU hemicubes (see element_rows.h).
#include "radiosity/elements/element_rows.h"

#include <algorithm>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/error.h"

namespace luz {
namespace {

class CpuElementRows final : public ElementRowSource {
public:
    CpuElementRows(const PatchMesh& patches, const HemicubeSettings& settings, SegmentClearFn segmentClear,
                   SpecularPathsFn specularFor)
        : patches_(patches), settings_(settings), segmentClear_(std::move(segmentClear)),
          specularFor_(std::move(specularFor)) {}

    void reset(const ElementMesh& elements) override {
        elements_ = &elements;
        hemicube_ = std::make_unique<HemicubeCpu>(elements.mesh, settings_,
                                                  specularFor_ ? specularFor_(elements.mesh) : nullptr);
    }

    uint32_t channels() const override { return hemicube_ ? hemicube_->channels() : 1u; }
    double rowBound() const override {
        return hemicube_ && hemicube_->specularPaths() ? hemicube_->specularPaths()->rowBound() : 1.0;
    }

    void rows(std::span<const uint32_t> shooters, std::span<float> out) override { make(shooters, out, true); }

    bool specularRows(std::span<const uint32_t> shooters, std::span<float> out) override {
        if (!hemicube_ || !hemicube_->specularPaths()) return false;
        make(shooters, out, false);
        return true;
    }

private:
    // direct: the whole row (the direct part by the closed forms, what came through mirrors and
    // glass by reciprocity: the shooter's own elements may see themselves in a mirror); else only
    // the reciprocal part.
    void make(std::span<const uint32_t> shooters, std::span<float> out, bool direct) {
        if (!elements_) throw Error("element rows: no element mesh");
        const ElementMesh& e = *elements_;
        const size_t n = e.size(), channels = this->channels(), rowSize = channels * n;
        if (out.size() != shooters.size() * rowSize) throw Error("element rows: output of the wrong size");
        tbb::parallel_for(size_t(0), shooters.size(), [&](size_t k) {
            const uint32_t p = shooters[k];
            const Patch& patch = patches_.patches[p];
            const uint32_t skipFirst = e.first[p], skipCount = e.first[p + 1] - e.first[p];
            const SpecularPaths* paths = hemicube_->specularPaths();
            if (shooterHoldsNoRadiosity(paths, e, p)) {  // no hemicube to make
                std::fill_n(out.begin() + ptrdiff_t(k * rowSize), rowSize, 0.0f);
                return;
            }
            std::vector<float> row(n), coverage(n), through(paths ? n : 0), throughChannels(channels == 3 ? 3 * n : 0);
            ExtendedRowParts parts{through, throughChannels};
            hemicube_->formFactorRow(HemicubeView{patch.centre, patch.normal, p, skipFirst, skipCount}, row, coverage,
                                     parts);
            elementShotRow(patches_, p, e, paths, row, coverage, through, throughChannels,
                           out.subspan(k * rowSize, rowSize), direct, segmentClear_);
        });
    }

    const PatchMesh& patches_;
    HemicubeSettings settings_;
    SegmentClearFn segmentClear_;
    SpecularPathsFn specularFor_;
    const ElementMesh* elements_ = nullptr;
    std::unique_ptr<HemicubeCpu> hemicube_;
};

}  // namespace

void elementShotRow(const PatchMesh& patches, uint32_t p, const ElementMesh& e, const SpecularPaths* paths,
                    std::span<float> row, std::span<const float> coverage, std::span<const float> through,
                    std::span<const float> throughChannels, std::span<float> out, bool direct,
                    const SegmentClearFn& segmentClear) {
    const Patch& patch = patches.patches[p];
    const uint32_t skipFirst = e.first[p], skipCount = e.first[p + 1] - e.first[p];
    std::fill(out.begin(), out.end(), 0.0f);
    // A mirror or pane with no diffuse part and no emission holds no radiosity (its column of the
    // patch rows is 0): it sends nothing, and the elements that see it get what lies beyond it
    // from the other senders' through parts. Its closed-form factors here only filled the element
    // rows up to the cap of 1, and the cap then scaled down the light those rows do gather
    // (mirror_lit_room: 324 of 404 rows capped, the image 0.72 of the patches').
    if (shooterHoldsNoRadiosity(paths, e, p)) return;
    // The direct part by the closed forms, the same in every channel; what came through mirrors
    // and glass by reciprocity, per channel where they tint.
    const size_t n = e.size();
    if (direct) {
        for (size_t j = 0; j < through.size(); ++j) row[j] -= through[j];
        shootingFactors(patches, p, e.mesh, skipFirst, skipCount, row, coverage, out.first(n), segmentClear);
    }
    addSpecularShots(patch.area, e.mesh, through, throughChannels, out, paths ? paths->rowBound() : 1.0);
}

std::unique_ptr<ElementRowSource> cpuElementRows(const PatchMesh& patches, const HemicubeSettings& settings,
                                                 SegmentClearFn segmentClear, SpecularPathsFn specularFor) {
    return std::make_unique<CpuElementRows>(patches, settings, std::move(segmentClear), std::move(specularFor));
}

}  // namespace luz
