// luz view with --subdivide-threshold: patches and elements (radiosity/element_solver.h). The
// element solve is not sliced: it runs once before the first frame, as `luz render --device cpu`
// runs it, and again (blocking) when an emitter's strength changes. The window then shows the
// elements' Gouraud mesh (T-junctions mended, radiosity/element_display.h) and the wireframe
// toggle outlines the elements, so a user sees where the resolution went.
#pragma once

#include <memory>
#include <vector>

#include "cli/options.h"
#include "radiosity/element_display.h"
#include "radiosity/element_solver.h"
#include "radiosity/patch_mesh.h"
#include "scene/scene.h"

namespace luz::view {

struct ElementView {
    std::shared_ptr<const ElementSolution> solution;
    ElementDisplay display;              // the mesh drawn and its vertex radiosity
    std::vector<glm::dvec3> vertexH;     // irradiance at the drawn vertices of textured elements (else empty)
    std::vector<uint32_t> outlineEdges;  // element outlines: pairs of display.mesh vertices
    double seconds = 0.0;
};

// emissionScale: per material (1 = the scene's), as the overlay's sliders set it; empty: all 1.
ElementView solveElementView(const Scene& scene, const PatchMesh& mesh, const RenderOptions& options,
                             const std::vector<float>& emissionScale = {});

}  // namespace luz::view
