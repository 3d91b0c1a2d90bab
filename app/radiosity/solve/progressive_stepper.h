// Progressive refinement as a resumable state machine (Cohen, Chen, Wallace, Greenberg, "A
// Progressive Refinement Approach to Fast Radiosity Image Generation", SIGGRAPH 1988): shots are
// taken a few at a time, and between them the current estimate (with the ambient term, section
// 4) can be shown. solveProgressive is this class run to the end, so there is one implementation.
//
// Rows of receiver factors F_ji depend only on geometry, never on emission: restart() and
// setEmission() keep every cached row, so changing a light re-solves without any new hemicube
// while the cache holds the rows (rowsRemade() counts the rows that had to be made twice).
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "radiosity/solve/problem.h"
#include "radiosity/solve/solvers.h"

namespace luz {

class ProgressiveStepper {
public:
    using Clock = std::chrono::steady_clock;

    // receiverFn must outlive the stepper; the problem is copied (setEmission changes it).
    ProgressiveStepper(FormFactorRowFn receiverFn, RadiosityProblem problem, const SolveOptions& options,
                       const ProgressiveOptions& progressive = {});

    // Shoots until done(), maxShots shots, or the deadline has passed (checked after each shot,
    // so one shot, or one batch of rows on a cache miss, may overrun it). Returns the shots taken.
    uint32_t step(uint32_t maxShots = std::numeric_limits<uint32_t>::max(),
                  Clock::time_point deadline = Clock::time_point::max());
    // Converged (unshot fraction below the tolerance), at the shot limit, or nothing left to shoot.
    bool done() const { return done_; }

    // Back to B = E with every cached row kept.
    void restart();
    // New emission (size n), then restart(): the rows stay valid, they do not depend on E.
    void setEmission(std::vector<glm::dvec3> emission);

    // B plus rho times the ambient estimate (ambient.h): what a frame shows now.
    std::vector<glm::dvec3> displayRadiosity() const;
    // The SolveResult solveProgressive returns, for the state reached so far.
    SolveResult result() const;

    const RadiosityProblem& problem() const { return problem_; }
    uint32_t shots() const { return shots_; }
    double unshotFraction() const { return fraction_; }
    uint64_t rowsMade() const { return rowsMade_; }      // hemicube rows made, in all
    uint64_t rowsRemade() const { return rowsRemade_; }  // of those, rows made before (cache full)
    size_t rowsCached() const { return cache_.size(); }
    double rowSeconds() const { return rowSeconds_; }    // wall time spent making rows

private:
    const float* rowFor(uint32_t shooter);
    void shoot();

    FormFactorRowFn receiverFn_;
    RadiosityProblem problem_;
    SolveOptions options_;
    ProgressiveOptions progressive_;
    uint64_t limit_ = 0;
    size_t rowSize_ = 0;  // floats a row: channels x patches
    size_t maxCachedRows_ = 0;
    std::unordered_map<uint32_t, std::vector<float>> cache_;
    std::vector<float> scratch_;
    std::vector<uint8_t> everMade_;
    std::vector<double> landing_;  // per patch: its shots' landing fraction (ambient.h), geometry only
    std::vector<glm::dvec3> B_, unshot_;
    std::vector<double> history_;
    uint32_t shots_ = 0;
    double fraction_ = 0.0;
    bool done_ = false;
    uint64_t rowsMade_ = 0, rowsRemade_ = 0;
    double rowSeconds_ = 0.0;
};

}  // namespace luz
