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
#include "radiosity/solve/shooting/shooting.h"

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
    // The most a row sums to (SpecularPaths::rowBound where surfaces both mirror and diffuse pass
    // light back and forth, else 1): the cap of a shot's landing fraction (ambient.h).
    virtual double rowBound() const { return 1.0; }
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

// One shot's receiver factors from patch p's hemicube over the elements, for the CPU's and the
// device's hemicubes alike: out (channels x elements) gets the direct part by the closed forms
// (shooting.h; only where `direct`) and what came through mirrors and glass by reciprocity
// (addSpecularShots: through, and throughChannels where they tint, as ExtendedRowParts holds
// them). row: the hemicube's whole row (its specular part is taken out of it here); paths: the
// element mesh's (may be null). A shooter that holds no radiosity gets a row of 0.
// Patch p is a pure mirror or pane (no diffuse part, no emission): it holds no radiosity, and its
// shots' rows are 0 (element_rows.cpp says why).
inline bool shooterHoldsNoRadiosity(const SpecularPaths* paths, const ElementMesh& e, uint32_t p) {
    return paths && e.first[p + 1] > e.first[p] && paths->specular(e.first[p]) && !paths->keepsOwnCells(e.first[p]);
}

void elementShotRow(const PatchMesh& patches, uint32_t p, const ElementMesh& e, const SpecularPaths* paths,
                    std::span<float> row, std::span<const float> coverage, std::span<const float> through,
                    std::span<const float> throughChannels, std::span<float> out, bool direct,
                    const SegmentClearFn& segmentClear);

std::unique_ptr<ElementRowSource> cpuElementRows(const PatchMesh& patches, const HemicubeSettings& settings,
                                                 SegmentClearFn segmentClear = {}, SpecularPathsFn specularFor = {});

}  // namespace luz
