// Receiver form factors by ray casting (Wallace, Elmquist & Haines, "A Ray Tracing Algorithm for
// Progressive Radiosity", SIGGRAPH 1989): the closed-form factor to the shooter's polygons
// (Baum, Rushmeier & Winget 1989), averaged over stratified points of the receiver, times the
// fraction of the shooter visible, measured by shadow rays between those points and stratified
// points on the shooter, each weighted by its differential form factor: both are the receiver's
// mean, as an element's radiosity is. (A grouped receiver: from its centre.) Unlike a hemicube at the shooter's centre, this sees the shooter as an
// area (penumbrae come out soft) and needs no cell to fall on a small receiver. Adaptive
// subdivision uses it to re-gather its children from the main shooters (element_solver.h).
#pragma once

#include <cstdint>
#include <span>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/shooting/shooting.h"

namespace luz {

// out[k] = F from receiver elements receivers[k] to patch `shooter` of
// `shooters`, with visibility from `samples` rays (rounded up to a square) through segmentClear,
// which must be thread-safe (rows are made in parallel). The pattern is jittered per receiver,
// deterministically.
void rayReceiverFactors(const PatchMesh& shooters, uint32_t shooter, const PatchMesh& receivers,
                        std::span<const uint32_t> which, uint32_t samples, const SegmentClearFn& segmentClear,
                        std::span<float> out);

}  // namespace luz
