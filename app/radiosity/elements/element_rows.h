// What a shot from a patch delivers to the elements (patches and elements, Cohen, Greenberg, Immel
// & Brock 1986): one hemicube at the patch's centre over the element mesh (its item buffer holds
// elements; the patch's own elements are not drawn), turned into receiver factors F_e,patch by
// shooting.h's rule (closed form from each element's centre to the patch polygons, times the
// visibility the hemicube measured). A source is told when the element mesh changes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "radiosity/elements/elements.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/shooting.h"

namespace luz {

class ElementRowSource {
public:
    virtual ~ElementRowSource() = default;
    // From now on rows are over these elements (kept by reference until the next reset).
    virtual void reset(const ElementMesh& elements) = 0;
    // out[k * elements + e] = F_e,shooters[k] for every element e (0 for the shooter's own); with
    // three channels (channels()), out[(3 k + c) * elements + e] is channel c's.
    virtual void rows(std::span<const uint32_t> shooters, std::span<float> out) = 0;
    // 3 where the mirrors and glass tint what they pass on (factors per channel, HemicubeCpu::
    // channels()), else 1; known after reset().
    virtual uint32_t channels() const { return 1; }
    // How many rows one call makes at about the cost of one (a GPU's batch); 1: no gain.
    virtual uint32_t preferredBatch() const { return 1; }
    // The part of rows() that came through mirrors and glass alone (the receivers' factors by
    // reciprocity, addSpecularShot), same layout; false, out untouched, where the source has no
    // specular paths. For what shadow rays cannot see: rays re-gathering split elements
    // (ray_factors.h) stop at a mirror.
    virtual bool specularRows(std::span<const uint32_t> shooters, std::span<float> out) {
        (void)shooters, (void)out;
        return false;
    }
};

// CPU hemicubes (HemicubeCpu with a HemicubeView at each patch), shooters in parallel (TBB).
// patches must outlive the source.
// specularFor (may be empty): the specular paths over each new element mesh (extended form
// factors, specular_paths.h; null for none); the shots then take their extended part by
// reciprocity (shooting.h, addSpecularShot).
using SpecularPathsFn = std::function<std::shared_ptr<const SpecularPaths>(const PatchMesh& elements)>;
std::unique_ptr<ElementRowSource> cpuElementRows(const PatchMesh& patches, const HemicubeSettings& settings,
                                                 SegmentClearFn segmentClear = {}, SpecularPathsFn specularFor = {});

}  // namespace luz
