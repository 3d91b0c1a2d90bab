// Receiver factors of elements for shots from patches (element_rows.h) from GPU hemicubes
// (HemicubeGpu::formFactorRow from a HemicubeView at the patch over the elements, with the
// coverage before the depth test), turned into receiver factors on the CPU by shooting.h's rule.
// The hemicubes of one call are batched, HemicubeGpu::batchSize() per submission.
#pragma once

#include <memory>

#include "radiosity/elements/element_rows.h"

namespace luz {

namespace vk {
class Context;
}

// context and patches must outlive the source. Needs fragmentStoresAndAtomics (luz::Error without).
// segmentClear (may be empty): the receiver factors' test for elements no cell falls on
// (shooting.h; radiosity_cpu.h's elementRowSegmentTest), as the CPU rows take it. specularFor (may
// be empty): the specular paths over each new element mesh, as cpuElementRows takes them: the
// hemicubes continue their specular cells on the device (HemicubeGpu's specular pass).
std::unique_ptr<ElementRowSource> gpuElementRows(vk::Context& context, const PatchMesh& patches,
                                                 const HemicubeSettings& settings, SegmentClearFn segmentClear = {},
                                                 SpecularPathsFn specularFor = {});

}  // namespace luz
