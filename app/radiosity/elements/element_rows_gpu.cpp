// Receiver factors of elements from GPU hemicubes at the patches (see element_rows_gpu.h).
#include "radiosity/elements/element_rows_gpu.h"

#include <vector>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"

namespace luz {
namespace {

class GpuElementRows final : public ElementRowSource {
public:
    GpuElementRows(vk::Context& context, const PatchMesh& patches, const HemicubeSettings& settings,
                   SegmentClearFn segmentClear)
        : context_(context), patches_(patches), settings_(settings), segmentClear_(std::move(segmentClear)) {}

    void reset(const ElementMesh& elements) override {
        elements_ = &elements;
        hemicube_.reset();  // its buffers are sized for the old elements
        hemicube_ = std::make_unique<HemicubeGpu>(context_, elements.mesh, settings_);
    }

    void rows(std::span<const uint32_t> shooters, std::span<float> out) override {
        if (!elements_) throw Error("element rows (GPU): no element mesh");
        const ElementMesh& e = *elements_;
        const size_t n = e.size();
        if (out.size() != shooters.size() * n) throw Error("element rows (GPU): output of the wrong size");
        std::vector<float> row(shooters.size() * n), coverage(shooters.size() * n);
        std::vector<HemicubeView> views(shooters.size());
        for (size_t k = 0; k < shooters.size(); ++k) {
            const uint32_t p = shooters[k];
            const Patch& patch = patches_.patches[p];
            views[k] = HemicubeView{patch.centre, patch.normal, p, e.first[p], e.first[p + 1] - e.first[p]};
        }
        hemicube_->formFactorRows(views, row, coverage);  // batchSize() hemicubes per submission
        tbb::parallel_for(size_t(0), shooters.size(), [&](size_t k) {
            const uint32_t p = shooters[k];
            shootingFactors(patches_, p, e.mesh, e.first[p], e.first[p + 1] - e.first[p], std::span(row).subspan(k * n, n),
                            std::span(coverage).subspan(k * n, n), out.subspan(k * n, n), segmentClear_);
        });
    }

    // One submission holds up to the hemicube's batch: asking for fewer rows wastes the round trip.
    uint32_t preferredBatch() const override { return hemicube_ ? hemicube_->batchSize() : 1u; }

private:
    vk::Context& context_;
    const PatchMesh& patches_;
    HemicubeSettings settings_;
    SegmentClearFn segmentClear_;
    const ElementMesh* elements_ = nullptr;
    std::unique_ptr<HemicubeGpu> hemicube_;
};

}  // namespace

std::unique_ptr<ElementRowSource> gpuElementRows(vk::Context& context, const PatchMesh& patches,
                                                 const HemicubeSettings& settings, SegmentClearFn segmentClear) {
    return std::make_unique<GpuElementRows>(context, patches, settings, std::move(segmentClear));
}

}  // namespace luz
