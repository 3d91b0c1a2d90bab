// Receiver factors of elements for shots from patches (element_rows.h) from GPU hemicubes
// (HemicubeGpu::formFactorRow from a HemicubeView at the patch over the elements, with the
// coverage before the depth test), turned into receiver factors on the CPU by shooting.h's rule.
// One submission per hemicube: the element solve runs its shooting on the CPU.
#pragma once

#include <memory>

#include "radiosity/element_rows.h"

namespace luz {

namespace vk {
class Context;
}

// context and patches must outlive the source. Needs fragmentStoresAndAtomics (luz::Error without).
std::unique_ptr<ElementRowSource> gpuElementRows(vk::Context& context, const PatchMesh& patches,
                                                 const HemicubeSettings& settings);

}  // namespace luz
