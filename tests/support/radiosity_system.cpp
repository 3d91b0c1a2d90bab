// A meshed scene and its CPU hemicube matrix, for solver tests.
#include "support/radiosity_system.h"

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace luz::test {

RadiositySystem makeRadiositySystem(const std::string& name, uint32_t patches, uint32_t hemicube) {
    RadiositySystem s;
    s.scene = loadScene(scenePath(name));
    MeshingOptions m;
    m.maxPatches = patches;
    s.mesh = meshScene(s.scene, m);
    s.problem = RadiosityProblem::fromScene(s.scene, s.mesh);
    HemicubeSettings h;
    h.resolution = hemicube;
    s.F.n = uint32_t(s.mesh.size());
    s.F.values = HemicubeCpu(s.mesh, h).formFactorMatrix();
    return s;
}

vk::ContextOptions validatedContext() {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = true;
    return o;
}

}  // namespace luz::test
