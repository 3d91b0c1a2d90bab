// luz view with --subdivide-threshold: patches and elements (radiosity/elements/element_stepper.h) solved
// in slices between frames, as LiveSolver does for patches, so the window shows the image from
// the first frame (unlit but for the emitters and the ambient estimate) and it improves as shots
// and subdivision passes land. It is the solve of `luz render --device cpu` (the same problem,
// options and stepper), so once done the screenshot is render's. Each change gives the window a
// new ElementFrame: the elements' Gouraud mesh (T-junctions mended, radiosity/elements/element_display.h),
// its vertex radiosity, and the element outlines for the wireframe toggle, so a user sees where
// the resolution went. A split changes the mesh (Change::mesh: re-upload it), a shot only the
// radiosity. A new emitter strength or a restart starts again from one element per patch,
// without blocking the window: the stepper is made anew (which costs only the patches' first
// problem: punctual lights' and the sky's first shots over the patches).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cli/options.h"
#include "radiosity/elements/element_display.h"
#include "radiosity/elements/element_rows.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "scene/scene.h"
#include "view/live_solver.h"

namespace luz {
class ElementStepper;
}

namespace luz::view {

struct ElementFrame {
    ElementDisplay display;              // the mesh drawn and its vertex radiosity
    std::vector<glm::dvec3> vertexH;     // irradiance at the drawn vertices of textured elements (else empty)
    std::vector<uint32_t> outlineEdges;  // element outlines: pairs of display.mesh vertices
};

class ElementLiveSolve {
public:
    enum class Change { none, radiosity, mesh };

    // scene and mesh must outlive it.
    ElementLiveSolve(const Scene& scene, const PatchMesh& mesh, const RenderOptions& options);
    ~ElementLiveSolve();

    // Works for about `budget` (a shot's rows or a subdivision pass may overrun it) unless paused,
    // done or the budget is 0, then says what changed since the last call (a restart, and the
    // first call, count as Change::mesh).
    Change step(std::chrono::duration<double> budget);
    bool done() const;
    // The finished solve has passed the physical bounds check, patches and elements, as luz render
    // checks them (radiosity/solve/physical_bounds.h; false while it runs). A violation throws
    // luz::Error from step(): the window then closes with exit 1.
    bool boundsChecked() const { return boundsChecked_; }
    void setPaused(bool paused) { paused_ = paused; }
    // From one element per patch again, with the current emission.
    void restart();
    // Emission scaled per material (scale[m] times the scene's E for material m, textured emission
    // included), then restart().
    void setEmissionScale(const std::vector<float>& perMaterial);

    const ElementFrame& frame() const { return frame_; }
    // frame() without the direct light of the first shots (raytrace/light/indirect_light.h), for
    // --direct pixel: meaningful once done(). One CPU hemicube per emitting element.
    ElementFrame indirectFrame() const;
    uint32_t passes() const;
    LiveSolverStats stats() const;

private:
    void rebuildFrame(bool meshChanged);
    ElementFrame frameOf(const std::vector<glm::dvec3>& radiosity) const;

    const Scene& scene_;
    const PatchMesh& mesh_;
    RadiositySettings settings_;
    std::unique_ptr<ElementRowSource> rows_;
    ElementProblemFn problemFor_;
    std::vector<float> scale_;  // per material; empty: the scene's emission
    std::unique_ptr<ElementStepper> stepper_;
    ElementFrame frame_;
    Change pending_ = Change::mesh;
    uint64_t meshVersion_ = 0;
    bool paused_ = false;
    uint32_t restarts_ = 0;
    uint64_t rowsBefore_ = 0;  // rows made by the steppers before the last restart
    double rowSecondsBefore_ = 0.0, stepSeconds_ = 0.0;
    std::string message_;  // how the solve stopped, once done
    RadiosityBound bound_;  // of the elements' last problem (the sliders' scale included)
    bool boundsChecked_ = false;
};

// The element solve run to the end, as the window shows it once done (for tests and scripts).
// emissionScale: per material (1 = the scene's); empty: all 1.
ElementFrame solveElementView(const Scene& scene, const PatchMesh& mesh, const RenderOptions& options,
                              const std::vector<float>& emissionScale = {});

}  // namespace luz::view
