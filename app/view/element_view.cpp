// luz view's patches-and-elements mode (see element_view.h).
#include "view/element_view.h"

#include <chrono>

#include "core/log.h"
#include "core/strings.h"
#include "radiosity/radiosity_cpu.h"
#include "raytrace/sky_light.h"
#include "render/raster_mesh.h"
#include "view/scene_pass.h"

namespace luz::view {

ElementView solveElementView(const Scene& sceneIn, const PatchMesh& mesh, const RenderOptions& o,
                             const std::vector<float>& emissionScale) {
    const auto t0 = std::chrono::steady_clock::now();
    Scene scaled;
    const Scene* scene = &sceneIn;
    if (!emissionScale.empty()) {
        scaled = sceneIn;
        for (size_t m = 0; m < scaled.materials.size() && m < emissionScale.size(); ++m)
            scaled.materials[m].emittedRadiance *= emissionScale[m];
        scene = &scaled;
    }
    RadiositySettings s;
    s.solver = o.solver;
    s.hemicube = o.hemicube;
    s.solve.tolerance = o.tolerance;
    s.solve.maxIterations = o.maxIterations;
    s.sky.radiance = skyRadianceFor(sceneIn, o.sky);
    if (o.memoryBudget) s.matrixBudgetBytes = o.memoryBudget;
    s.elements.subdivision.threshold = o.subdivideThreshold;
    s.elements.subdivision.minElementSize = o.minElementSize;
    const RadiositySolution solution = solveRadiosityCpu(*scene, mesh, s);
    ElementView v;
    v.solution = solution.elements;
    const ElementSolution& e = *v.solution;
    v.display = elementDisplay(e.elements, e.elementRadiosity);
    if (!e.elements.mesh.texturing.empty())
        v.vertexH = elementDisplay(e.elements, patchIrradiance(e.elements.mesh, e.elementRadiosity)).vertexRadiosity;
    v.outlineEdges = patchEdgeIndices(v.display.mesh);
    v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log::info(strf("patches and elements: %zu elements on %zu patches after %u subdivision pass(es), %.2f s; %s",
                   e.elements.size(), mesh.size(), e.passes, v.seconds, solution.result.message.c_str()));
    return v;
}

}  // namespace luz::view
