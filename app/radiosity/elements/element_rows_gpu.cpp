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
                   SegmentClearFn segmentClear, SpecularPathsFn specularFor)
        : context_(context), patches_(patches), settings_(settings), segmentClear_(std::move(segmentClear)),
          specularFor_(std::move(specularFor)) {}

    void reset(const ElementMesh& elements) override {
        elements_ = &elements;
        hemicube_.reset();  // its buffers are sized for the old elements
        paths_ = specularFor_ ? specularFor_(elements.mesh) : nullptr;
        hemicube_ = std::make_unique<HemicubeGpu>(context_, elements.mesh, settings_, paths_);
    }

    uint32_t channels() const override { return hemicube_ ? hemicube_->channels() : 1u; }
    double rowBound() const override { return paths_ ? paths_->rowBound() : 1.0; }

    void rows(std::span<const uint32_t> shooters, std::span<float> out) override { make(shooters, out, true); }

    bool specularRows(std::span<const uint32_t> shooters, std::span<float> out) override {
        if (!paths_) return false;
        make(shooters, out, false);
        return true;
    }

    // One submission holds up to the hemicube's batch: asking for fewer rows wastes the round trip.
    uint32_t preferredBatch() const override { return hemicube_ ? hemicube_->batchSize() : 1u; }

private:
    // As the CPU twin's (element_rows.cpp): direct, the whole row; else only its reciprocal part.
    void make(std::span<const uint32_t> shooters, std::span<float> out, bool direct) {
        if (!elements_) throw Error("element rows (GPU): no element mesh");
        const ElementMesh& e = *elements_;
        const size_t n = e.size(), channels = this->channels(), rowSize = channels * n;
        if (out.size() != shooters.size() * rowSize) throw Error("element rows (GPU): output of the wrong size");
        std::vector<float> row(shooters.size() * n), coverage(shooters.size() * n);
        std::vector<float> through(paths_ ? shooters.size() * n : 0), throughChannels(channels == 3 ? 3 * through.size() : 0);
        std::vector<HemicubeView> views(shooters.size());
        for (size_t k = 0; k < shooters.size(); ++k) {
            const uint32_t p = shooters[k];
            const Patch& patch = patches_.patches[p];
            views[k] = HemicubeView{patch.centre, patch.normal, p, e.first[p], e.first[p + 1] - e.first[p]};
        }
        hemicube_->formFactorRows(views, row, coverage, through, throughChannels);  // batchSize() per submission
        tbb::parallel_for(size_t(0), shooters.size(), [&](size_t k) {
            const std::span<const float> mine = paths_ ? std::span<const float>(through).subspan(k * n, n)
                                                       : std::span<const float>();
            const std::span<const float> mineChannels =
                channels == 3 ? std::span<const float>(throughChannels).subspan(3 * k * n, 3 * n) : std::span<const float>();
            elementShotRow(patches_, shooters[k], e, paths_.get(), std::span(row).subspan(k * n, n),
                           std::span(coverage).subspan(k * n, n), mine, mineChannels, out.subspan(k * rowSize, rowSize),
                           direct, segmentClear_);
        });
    }

    vk::Context& context_;
    const PatchMesh& patches_;
    HemicubeSettings settings_;
    SegmentClearFn segmentClear_;
    SpecularPathsFn specularFor_;
    std::shared_ptr<const SpecularPaths> paths_;
    const ElementMesh* elements_ = nullptr;
    std::unique_ptr<HemicubeGpu> hemicube_;
};

}  // namespace

std::unique_ptr<ElementRowSource> gpuElementRows(vk::Context& context, const PatchMesh& patches,
                                                 const HemicubeSettings& settings, SegmentClearFn segmentClear,
                                                 SpecularPathsFn specularFor) {
    return std::make_unique<GpuElementRows>(context, patches, settings, std::move(segmentClear), std::move(specularFor));
}

}  // namespace luz
