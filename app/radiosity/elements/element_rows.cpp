// Receiver factors of elements for shots from patches, on CPU hemicubes (see element_rows.h).
#include "radiosity/elements/element_rows.h"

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

    void rows(std::span<const uint32_t> shooters, std::span<float> out) override {
        if (!elements_) throw Error("element rows: no element mesh");
        const ElementMesh& e = *elements_;
        const size_t n = e.size();
        if (out.size() != shooters.size() * n) throw Error("element rows: output of the wrong size");
        tbb::parallel_for(size_t(0), shooters.size(), [&](size_t k) {
            const uint32_t p = shooters[k];
            const Patch& patch = patches_.patches[p];
            const uint32_t skipFirst = e.first[p], skipCount = e.first[p + 1] - e.first[p];
            std::vector<float> row(n), coverage(n), through(hemicube_->specularPaths() ? n : 0);
            ExtendedRowParts parts{through};
            hemicube_->formFactorRow(HemicubeView{patch.centre, patch.normal, p, skipFirst, skipCount}, row, coverage,
                                     parts);
            // The direct part by the closed forms, what came through mirrors and glass by
            // reciprocity (the shooter's own elements may see themselves in a mirror).
            for (size_t j = 0; j < through.size(); ++j) row[j] -= through[j];
            shootingFactors(patches_, p, e.mesh, skipFirst, skipCount, row, coverage, out.subspan(k * n, n),
                            segmentClear_);
            if (!through.empty()) addSpecularShot(patch.area, e.mesh, through, out.subspan(k * n, n));
        });
    }

private:
    const PatchMesh& patches_;
    HemicubeSettings settings_;
    SegmentClearFn segmentClear_;
    SpecularPathsFn specularFor_;
    const ElementMesh* elements_ = nullptr;
    std::unique_ptr<HemicubeCpu> hemicube_;
};

}  // namespace

std::unique_ptr<ElementRowSource> cpuElementRows(const PatchMesh& patches, const HemicubeSettings& settings,
                                                 SegmentClearFn segmentClear, SpecularPathsFn specularFor) {
    return std::make_unique<CpuElementRows>(patches, settings, std::move(segmentClear), std::move(specularFor));
}

}  // namespace luz
