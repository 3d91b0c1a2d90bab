// The radiosity solve of luz view, run in bounded slices between frames so the window stays
// interactive: progressive refinement (a ProgressiveStepper: a few shots per slice, each frame
// showing B plus the ambient term, after its rows are made a batch per slice where they fit the
// budget, as luz render makes them) or Jacobi (the matrix built a slice of rows at a time, then one
// sweep per slice, so each iteration is shown). CPU stages, as `luz render --device cpu`,
// punctual lights included as their first shot (radiosity_cpu.h).
//
// Form factors depend on geometry only: changing an emitter's strength re-solves from the rows
// (or matrix) already made, and nothing here ever recomputes them while they fit the budget;
// stats().rowsMade / rowsRemade count them so the overlay and tests can show it.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/shooting/shooting_rows.h"
#include "radiosity/solve/solvers.h"
#include "raytrace/light/specular/caustic_light.h"
#include "raytrace/light/sky_light.h"
#include "scene/scene.h"

namespace luz {
class ProgressiveStepper;
}

namespace luz::view {

struct LiveSolverSettings {
    Solver solver = Solver::progressive;  // progressive or jacobi
    uint32_t hemicube = 128;
    SolveOptions solve;
    uint64_t memoryBudgetBytes = uint64_t(256) << 20;  // row cache, or the Jacobi matrix
    SkyOptions sky;  // the uniform sky's first shot for unlit scenes (radiance 0: none)
    SpecularPathOptions specular;  // extended form factors through mirrors and glass (specular_paths.h)
    uint32_t causticRays = CausticOptions{}.raysPerPatch;  // the punctual lights' light rays (caustic_light.h)
};

struct LiveSolverStats {
    std::string solver;
    size_t patches = 0;
    uint32_t iterations = 0;     // shots (progressive) or sweeps (Jacobi)
    std::string measureName;     // "unshot fraction" or "residual"
    double measure = 1.0;        // its current value
    bool done = false, converged = false, paused = false;
    uint64_t rowsMade = 0;       // form-factor rows made (hemicubes), over the whole run
    uint64_t rowsRemade = 0;     // rows made a second time (never, while they fit the budget)
    // Progressive with every row made first: receivers whose factors summed above 1 before the
    // column bound (shot_balance.h), 0 until the rows are made.
    uint32_t receiversAboveHemisphere = 0;
    size_t matrixRows = 0;       // Jacobi: rows of F made so far (of patches)
    uint32_t restarts = 0;       // restart() and emission changes
    double formFactorSeconds = 0.0;  // every form factor made, over the whole run
    double solveSeconds = 0.0;       // the current solve, since the last restart or emission change
    std::string message;         // how it stopped, once done
};

// The solve's slice of the next frame (ms): `share` of the time it and the ray pass take, given
// the ray pass's time in the last frame (ms), and never less than minSliceMs (--slice-ms). A slow
// ray pass then slows the frame, not the solve: with a fixed slice, mirror_glass's 140 ms CPU
// ray pass left the solve 5 % of each frame and it converged ten times slower than the Cornell box.
// (The rest of the frame is not counted: a vsync wait in it would feed back into the slice.)
constexpr double kSolveShare = 0.5;
double solveSliceMs(double minSliceMs, double otherFrameMs, double share = kSolveShare);
constexpr double kMaxSliceMs = 500.0;  // a frame a second at worst keeps the window responsive

class LiveSolver {
public:
    // scene and mesh must outlive the solver. Throws luz::Error for gauss-seidel/direct (not
    // live solvers) or a Jacobi matrix above the budget.
    LiveSolver(const Scene& scene, const PatchMesh& mesh, const LiveSolverSettings& settings);
    ~LiveSolver();

    // Works for about `budget` (a shot, a batch of rows or a sweep may overrun it); nothing when
    // paused or done. Returns true when the solution shown changed. When the solve finishes it
    // checks the physical bounds as luz render does and throws luz::Error on a violation
    // (radiosity/solve/physical_bounds.h): the window then closes with exit 1.
    bool step(std::chrono::duration<double> budget);
    bool done() const;
    void setPaused(bool paused) { paused_ = paused; }
    bool paused() const { return paused_; }
    // Back to B = E, keeping every form factor made.
    void restart();
    // Emission scaled per material (scale[m] times the scene's E for material m), then restart().
    void setEmissionScale(const std::vector<float>& perMaterial);

    // The solution a frame shows now: progressive with the ambient term, Jacobi the last sweep.
    std::vector<glm::dvec3> radiosity() const;
    // That solution without the direct light of its first shots (raytrace/light/indirect_light.h),
    // for --direct pixel, whose ray pass adds each pixel's own: meaningful once done() (before,
    // the emitters may not have shot). Costs one CPU hemicube per emitting patch.
    std::vector<glm::dvec3> indirectRadiosity() const;
    LiveSolverStats stats() const;
    // The finished solve has passed the physical bounds check (false while it runs).
    bool boundsChecked() const { return boundsChecked_; }

private:
    const Scene& scene_;
    const PatchMesh& mesh_;
    LiveSolverSettings settings_;
    RadiosityProblem problem_;
    std::vector<glm::dvec3> baseEmission_, directPart_;  // E of emitters; rho H of punctual lights
    std::vector<float> emissionScale_;                   // per material (setEmissionScale); empty: 1
    HemicubeCpu hemicube_;
    FormFactorRowFn rowFn_;
    std::unique_ptr<ProgressiveStepper> stepper_;
    // Progressive where every row fits the budget: the rows are made first, a batch per slice, and
    // take the column bound (shot_balance.h) before the first shot, as luz render's do; the stepper
    // then reads them. Null once done (or when they do not fit: rows as shots need them).
    std::unique_ptr<ShootingRowsBuilder> builder_;
    size_t builderRows_ = 0;
    std::vector<float> rows_;
    ShotBalance balance_;
    void startShooting(const FormFactorRowFn& rows, uint64_t cacheBytes, uint32_t prefetch);
    // Jacobi state.
    FormFactorMatrix F_;
    size_t matrixRows_ = 0;
    std::vector<glm::dvec3> B_, next_;
    uint32_t sweeps_ = 0;
    double residual_ = 1.0;
    double q_ = 0.0;  // reflectedFractionBound of the finished matrix: the stop test is residual / (1 - q)
    bool jacobiDone_ = false;
    double matrixSeconds_ = 0.0, sweepSeconds_ = 0.0;
    double stepSeconds_ = 0.0;
    double solveSecondsBefore_ = 0.0;  // solve time of the runs before the last restart
    bool paused_ = false;
    uint32_t restarts_ = 0;
    bool boundsChecked_ = false;  // the physical bounds, once per finished solve
};

}  // namespace luz::view
