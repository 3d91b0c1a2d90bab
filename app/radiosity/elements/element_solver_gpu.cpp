// Patches and elements with the shooting on the device (see element_solver_gpu.h).
#include "radiosity/elements/element_solver_gpu.h"

#include <chrono>

#include "radiosity/solve/ambient.h"
#include "radiosity/elements/element_rows_gpu.h"
#include "radiosity/elements/element_split.h"
#include "radiosity/solve/solvers.h"

namespace luz {

ElementSolution solveElementsGpu(vk::Context& context, const PatchMesh& patches, const HemicubeSettings& hemicube,
                                 const ElementProblemFn& problemFor, const SolveOptions& solve,
                                 const ElementOptions& options, const ElementShooterGpuOptions& gpu,
                                 ElementGpuTimes* times, const SpecularPathsFn& specularFor) {
    using Clock = std::chrono::steady_clock;
    ElementSolution out;
    ElementMesh& e = out.elements;
    e = makeElements(patches);
    RadiosityProblem element = problemFor(e.mesh);
    RadiosityProblem patch = patchProblemOf(e, element);
    const uint32_t n = e.patchCount();
    ElementShotState state;
    state.received.assign(e.size(), glm::dvec3(0.0));
    state.unshot = patch.emission;
    state.sent.assign(n, glm::dvec3(0.0));
    state.history.push_back(unshotFraction(patch, state.unshot));
    const uint64_t limit = solve.maxIterations ? solve.maxIterations : uint64_t(kDefaultShotsPerPatch) * std::max(n, 1u);

    ElementShooterGpu shooter(context, patches, hemicube, gpu);
    // Rows for the splits (batched GPU hemicubes, receiver factors on the CPU): what the main
    // shooters sent each element, and the children's new light where options.regatherRays is unset
    // (with it, the children re-gather by CPU shadow rays, element_split.h).
    const auto regather = gpuElementRows(context, patches, hemicube, {}, specularFor);
    ElementGpuTimes local;
    ElementGpuTimes& t = times ? *times : local;
    auto shoot = [&]() {
        const auto t0 = Clock::now();
        shooter.shoot(e, element, patch, state, solve.tolerance, limit, specularFor ? specularFor(e.mesh) : nullptr);
        t.shootSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
    };
    shoot();
    // The main shooters' light on each element: the shots are on the device, so each split adds
    // theirs since the last one by rows (element_split.h).
    MainLight main;
    main.tallied = false;
    for (uint32_t pass = 0; pass < options.maxPasses; ++pass) {
        const ElementLight light{e, element, patch, state.received, &patches};
        const SplitPass split = splitAndShare(light, state.sent, *regather, problemFor, options, &main);
        out.regatherRows += split.regatherRows;
        t.regatherSeconds += split.rowSeconds;
        if (split.elementsSplit == 0) break;
        out.elementsSplit += split.elementsSplit;
        ++out.passes;
        for (uint32_t p = 0; p < n; ++p) state.unshot[p] += split.patchChange[p];
        shoot();
    }
    t.submissions = shooter.submissions();
    t.gpuSeconds = shooter.gpuSeconds();
    out.rowsMade = shooter.hemicubes() + out.regatherRows;
    out.rowSeconds = t.shootSeconds + t.regatherSeconds;

    // As the CPU stepper finishes (ElementStepper::solution): B_e with the ambient term, patch B
    // the area mean of its elements'.
    const std::vector<glm::dvec3> H = ambientIrradiance(patch, state.unshot, state.landing);
    out.elementRadiosity.resize(e.size());
    out.elementEmission = element.emission;
    out.elementMirroredShot = element.mirroredShot;
    std::vector<glm::dvec3> patchB(n, glm::dvec3(0.0));
    for (size_t i = 0; i < e.size(); ++i) {
        out.elementRadiosity[i] = element.emission[i] + state.received[i] + element.rho[i] * H[e.parent[i]];
        patchB[e.parent[i]] += out.elementRadiosity[i] * (element.area[i] / patch.area[e.parent[i]]);
    }
    SolveResult& r = out.result;
    r.solver = "progressive";
    r.radiosity = std::move(patchB);
    r.iterations = uint32_t(std::min<uint64_t>(state.shots, UINT32_MAX));
    r.history = state.history;
    r.unshotFraction = state.fraction;
    r.errorBound = ambientShare(patch, H, out.elementRadiosity);
    describeStop(r, solve.tolerance, "unshot fraction", state.fraction, "progressive over elements (GPU)");
    return out;
}

}  // namespace luz
