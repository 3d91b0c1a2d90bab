// Progressive refinement over patches and elements on the GPU (Cohen, Greenberg, Immel & Brock
// 1986; Cohen, Chen, Wallace & Greenberg 1988): the device twin of the element stepper's shooting
// (element_stepper.h). Per shot, in one command buffer with no host round trip: the patch with the
// most unshot power is chosen by a GPU reduction (progressive_select.comp over the patches), its
// hemicube over the elements is rasterized (HemicubeGpu's shooter source over elements, rows
// cached on the device), every element gathers B_e += rho_e F_e,i dB_i with F_e,i shooting.h's
// rule (progressive_element_distribute.comp), and every patch's unshot radiosity gathers its
// elements' shares, dB_p += sum_{e in p} dB_e A_e / A_p (progressive_element_gather.comp, one
// invocation per patch over its consecutive elements). Many shots per submission, the unshot
// fraction read back once per submission. Between calls the caller may split elements (the CPU's
// subdivision pass, element_split.h) and call again with the new mesh and the state it left.
// Through mirrors and glass (extended form factors, Sillion & Puech 1989) the hemicubes continue
// their specular cells on the device (HemicubeGpu's specular pass) and each shot's factors are
// made whole first (progressive_factors.comp: the direct part by the closed forms and the scale,
// the specular part by reciprocity, per channel where they tint, as element_rows.h's
// elementShotRow): for every shooter at once where rows and factors fit the cache, else inside
// each shot from the hemicube it draws.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/elements.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/solve/problem.h"

namespace luz {

namespace vk {
class Context;
}

// What the shooting carries from one call to the next (and through a split).
struct ElementShotState {
    std::vector<glm::dvec3> received;  // per element: the light received so far, B_e - E_e (no ambient)
    std::vector<glm::dvec3> unshot;    // per patch: unshot radiosity
    std::vector<glm::dvec3> sent;      // per patch: all the radiosity it has shot
    std::vector<double> landing;       // per patch: its shots' landing fraction (ambient.h; empty: none yet)
    uint64_t shots = 0;                // in all, over every call
    double fraction = 1.0;             // unshot fraction when the last call stopped
    std::vector<double> history;       // the unshot fraction after each submission
};

struct ElementShooterGpuOptions {
    bool float64 = false;            // received light and unshot radiosity in double (needs shaderFloat64)
    uint32_t shotsPerSubmit = 32;    // to start with; then adapted to ~0.1-0.5 s per submission
    // Device row cache (rows and coverage: 8 bytes per entry; through mirrors and glass 12, or 24
    // where they tint, plus the factors: 4 per entry and channel).
    uint64_t cacheBytes = uint64_t(512) << 20;
    // Where the cache holds every row, the first call makes them all first, batched
    // (HemicubeGpu::fillShooterCache), so no shot draws; later calls (after a split: few shots)
    // and a cache too small draw each new shooter's hemicube inside its shot.
    bool prefill = true;
};

class ElementShooterGpu {
public:
    // context and patches must outlive it. Needs fragmentStoresAndAtomics (luz::Error without).
    ElementShooterGpu(vk::Context& context, const PatchMesh& patches, const HemicubeSettings& hemicube,
                      const ElementShooterGpuOptions& options = {});
    ~ElementShooterGpu();

    // Shoots over these elements (element: their E, rho and area; patch: the patches' area means,
    // patchProblemOf) until the unshot fraction is below tolerance or `limit` shots have been made
    // in all. state: sized for these elements and patches on entry, updated on return. specular
    // (may be null): the mirrors' and glass's paths over these elements (specular_paths.h).
    void shoot(const ElementMesh& elements, const RadiosityProblem& element, const RadiosityProblem& patch,
               ElementShotState& state, double tolerance, uint64_t limit,
               std::shared_ptr<const SpecularPaths> specular = nullptr);

    uint32_t submissions() const;  // so far, all calls
    uint64_t hemicubes() const;    // rasterized so far, all calls (a shooter's row is cached per call)
    double gpuSeconds() const;     // device time of the shots (zero without timestamps)

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace luz
