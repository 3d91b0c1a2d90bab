// B without the direct light: the first shots of punctual lights, the sky and the area emitters.
#include "raytrace/light/indirect_light.h"

#include <algorithm>
#include <chrono>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/ray_factors.h"
#include "radiosity/mesh/contacts.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/radiosity_cpu.h"

namespace luz {
namespace {

// The scene's E per item, times its material's scale.
RadiosityProblem scaledProblem(const Scene& scene, const PatchMesh& mesh, std::span<const float> emissionScale) {
    RadiosityProblem base = RadiosityProblem::fromScene(scene, mesh);
    if (!emissionScale.empty())
        for (size_t i = 0; i < mesh.size(); ++i) {
            const uint32_t m = mesh.patches[i].material;
            base.emission[i] *= double(m < emissionScale.size() ? emissionScale[m] : 1.0f);
        }
    return base;
}

}  // namespace

std::vector<glm::dvec3> emitterIrradiance(const Scene& scene, const PatchMesh& mesh, uint32_t hemicube,
                                          IndirectLightStats* stats, std::span<const float> emissionScale) {
    const auto t0 = std::chrono::steady_clock::now();
    const RadiosityProblem base = scaledProblem(scene, mesh, emissionScale);
    std::vector<uint32_t> emitters;
    for (uint32_t j = 0; j < mesh.size(); ++j)
        if (base.emission[j] != glm::dvec3(0.0)) emitters.push_back(j);
    std::vector<glm::dvec3> H(mesh.size(), glm::dvec3(0.0));
    if (!emitters.empty()) {
        HemicubeSettings settings;
        settings.resolution = hemicube;
        const HemicubeCpu cube(mesh, settings);
        const FormFactorRowFn rowFn = shootingRowFn(mesh, cube);
        // Rows in parallel, a chunk at a time, added in emitter order: the sum does not depend on threads.
        const size_t n = mesh.size(), chunk = 32;
        std::vector<float> rows(chunk * n);
        for (size_t first = 0; first < emitters.size(); first += chunk) {
            const size_t count = std::min(chunk, emitters.size() - first);
            tbb::parallel_for(size_t(0), count, [&](size_t k) {
                rowFn(emitters[first + k], std::span(rows).subspan(k * n, n));  // row[i] = F_i,emitter
            });
            for (size_t k = 0; k < count; ++k) {
                const glm::dvec3 E = base.emission[emitters[first + k]];
                for (size_t i = 0; i < n; ++i) H[i] += double(rows[k * n + i]) * E;
            }
        }
    }
    if (stats) {
        stats->emitters = emitters.size();
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return H;
}

std::vector<glm::dvec3> emitterIrradianceByRays(const Scene& scene, const PatchMesh& patches, const PatchMesh& elements,
                                                uint32_t samples, const SegmentClearFn& segmentClear,
                                                IndirectLightStats* stats, std::span<const float> emissionScale) {
    const auto t0 = std::chrono::steady_clock::now();
    const RadiosityProblem base = scaledProblem(scene, patches, emissionScale);
    std::vector<uint32_t> all(elements.size());
    for (uint32_t i = 0; i < elements.size(); ++i) all[i] = i;
    std::vector<glm::dvec3> H(elements.size(), glm::dvec3(0.0));
    std::vector<float> factors(elements.size());
    size_t emitters = 0;
    // Emitter by emitter, in patch order (each call is parallel inside): deterministic.
    for (uint32_t s = 0; s < patches.size(); ++s) {
        const glm::dvec3 E = base.emission[s];
        if (E == glm::dvec3(0.0)) continue;
        ++emitters;
        rayReceiverFactors(patches, s, elements, all, samples, segmentClear, factors);
        for (size_t i = 0; i < elements.size(); ++i) H[i] += double(factors[i]) * E;
    }
    if (stats) {
        stats->emitters = emitters;
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return H;
}

std::vector<glm::dvec3> radiosityWithoutDirect(const Scene& scene, const PatchMesh& mesh,
                                               std::span<const glm::dvec3> radiosity,
                                               std::span<const glm::dvec3> problemEmission,
                                               std::span<const glm::dvec3> mirroredShot, uint32_t hemicube,
                                               IndirectLightStats* stats, std::span<const float> emissionScale) {
    const std::vector<glm::dvec3> H = emitterIrradiance(scene, mesh, hemicube, stats, emissionScale);
    return radiosityWithoutDirect(scene, mesh, radiosity, problemEmission, mirroredShot, H, emissionScale);
}

std::vector<glm::dvec3> elementRadiosityWithoutDirect(const Scene& scene, const PatchMesh& patches,
                                                      const ElementSolution& solution, uint32_t hemicube,
                                                      IndirectLightStats* stats, std::span<const float> emissionScale) {
    const PatchMesh& elements = solution.elements.mesh;
    const std::vector<glm::dvec3> H =
        solution.directRaySamples > 0
            ? emitterIrradianceByRays(scene, patches, elements, solution.directRaySamples, sceneSegmentTest(scene), stats,
                                      emissionScale)
            : emitterIrradiance(scene, elements, hemicube, stats, emissionScale);
    return radiosityWithoutDirect(scene, elements, solution.elementRadiosity, solution.elementEmission,
                                  solution.elementMirroredShot, H, emissionScale);
}

std::vector<glm::dvec3> radiosityWithoutDirect(const Scene& scene, const PatchMesh& mesh,
                                               std::span<const glm::dvec3> radiosity,
                                               std::span<const glm::dvec3> problemEmission,
                                               std::span<const glm::dvec3> mirroredShot,
                                               std::span<const glm::dvec3> H, std::span<const float> emissionScale) {
    if (radiosity.size() != mesh.size() || problemEmission.size() != mesh.size() || H.size() != mesh.size() ||
        (!mirroredShot.empty() && mirroredShot.size() != mesh.size()))
        throw Error(strf("direct light: %zu radiosities, %zu emissions, %zu irradiances and %zu mirrored shots for %zu "
                         "patches", radiosity.size(), problemEmission.size(), H.size(), mirroredShot.size(), mesh.size()));
    const RadiosityProblem base = scaledProblem(scene, mesh, emissionScale);
    std::vector<glm::dvec3> out(mesh.size());
    for (size_t i = 0; i < mesh.size(); ++i) {
        // The punctual lights' and the sky's first shot, less what came through mirrors (the pixel
        // pass does not add that back).
        glm::dvec3 firstShot = problemEmission[i] - base.emission[i];
        if (!mirroredShot.empty()) firstShot -= mirroredShot[i];
        // Never below E: what is left of B is light, and noise in the estimates must not make it negative.
        out[i] = glm::max(radiosity[i] - firstShot - base.rho[i] * H[i], base.emission[i]);
    }
    return out;
}

}  // namespace luz
