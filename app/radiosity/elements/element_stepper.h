// Progressive refinement over patches and elements as a resumable state machine (Cohen,
// Greenberg, Immel & Brock 1986; Cohen, Chen, Wallace & Greenberg 1988, section 5), so a window
// can show the elements' light between slices of work as ProgressiveStepper does for patches: the
// patch with the most unshot power shoots its unshot radiosity dB_i to every element,
// B_e += rho_e F_e,i dB_i; what an element receives is unshot radiosity of its patch in proportion
// to area (dB_p += dB_e A_e / A_p), so the patch's radiosity stays the area-weighted mean of its
// elements'. Memory and hemicubes are O(patches), the accuracy of the shading that of the elements.
//
// When the shooting has converged, a subdivision pass (element_split.h) splits the elements with
// too much variation and shares out what their parents received; the shooting then goes on with
// the new elements receiving, and the next pass may split further. solveElements
// (element_solver.h) is this run to the end, so there is one implementation.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "radiosity/elements/element_options.h"
#include "radiosity/elements/element_rows.h"
#include "radiosity/elements/element_solver.h"
#include "radiosity/elements/elements.h"
#include "radiosity/elements/element_split.h"
#include "radiosity/solve/problem.h"

namespace luz {

class ElementStepper {
public:
    using Clock = std::chrono::steady_clock;

    // patches and rows must outlive the stepper (rows keeps a reference to elements()). Starts from one element per patch
    // (problemFor over the patches is called here: for punctual lights or the sky, their rays).
    ElementStepper(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                   const SolveOptions& solve, const ElementOptions& options = {});
    ElementStepper(const ElementStepper&) = delete;
    ElementStepper& operator=(const ElementStepper&) = delete;

    // Shoots, and splits when the shooting has converged, until done(), maxShots shots, or the
    // deadline has passed (checked after each shot and each subdivision pass, so one shot, one
    // batch of rows on a cache miss, or one pass with its re-gathering may overrun it). Returns
    // true when the element radiosity changed (a shot or a split).
    bool step(uint32_t maxShots = std::numeric_limits<uint32_t>::max(),
              Clock::time_point deadline = Clock::time_point::max());
    // Every subdivision pass made (or one that split nothing) after a converged shooting: the
    // solution solveElements returns.
    bool done() const { return phase_ == Phase::finished; }
    // The shooting over the current elements has stopped (converged or at the shot limit): a
    // subdivision pass comes next, unless done().
    bool shootingStopped() const { return phase_ != Phase::shooting; }

    const ElementMesh& elements() const { return out_.elements; }
    // +1 at every split: the elements (and the drawn mesh) changed since a caller last looked.
    uint64_t meshVersion() const { return meshVersion_; }
    // B_e to display now: E + received + rho times the ambient estimate (ambient.h).
    std::vector<glm::dvec3> displayRadiosity() const;
    // What solveElements returns, for the state reached so far.
    ElementSolution solution() const;

    uint64_t shots() const { return shots_; }
    double unshotFraction() const { return fraction_; }
    uint32_t passes() const { return out_.passes; }
    uint64_t rowsMade() const { return out_.rowsMade; }
    double rowSeconds() const { return out_.rowSeconds; }

private:
    enum class Phase { shooting, splitting, finished };
    const float* rowFor(uint32_t shooter);
    void makeRows(std::span<const uint32_t> shooters, std::span<float> out);
    bool shoot();    // one shot; false (and nothing shot) when the shooting has stopped
    bool refine();   // one subdivision pass; false when nothing was split

    const PatchMesh& patches_;
    ElementRowSource& rows_;
    ElementProblemFn problemFor_;
    SolveOptions solve_;
    ElementOptions options_;
    ElementSolution out_;  // the elements and the counters; radiosity filled by solution()
    RadiosityProblem element_, patch_;
    std::vector<glm::dvec3> received_, unshot_, shot_;
    std::vector<double> landing_;  // per patch: its shots' landing fraction (ambient.h)
    MainLight main_;  // the main shooters from the first split on, and what they sent each element
    std::unordered_map<uint32_t, std::vector<float>> cache_;
    std::vector<double> history_;
    uint64_t shots_ = 0, limit_ = 0, meshVersion_ = 0;
    uint32_t attempted_ = 0;  // subdivision passes tried
    double fraction_ = 0.0;
    Phase phase_ = Phase::shooting;
};

}  // namespace luz
