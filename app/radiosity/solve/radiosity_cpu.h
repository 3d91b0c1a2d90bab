// The CPU reference radiosity stage end to end: hemicube form factors (full matrix, or rows on
// demand for progressive refinement) and the chosen solver, timed. `--device cpu`.
#pragma once

#include <cstdint>
#include <memory>

#include "radiosity/elements/element_gathering.h"
#include "radiosity/elements/element_solver.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/shooting/shooting_rows.h"
#include "radiosity/solve/solvers.h"
#include "radiosity/form_factors/specular_paths.h"
#include "raytrace/light/direct_light.h"
#include "raytrace/light/sky_light.h"
#include "scene/scene.h"

namespace luz {

struct RadiositySettings {
    Solver solver = Solver::progressive;
    uint32_t hemicube = 128;
    HemicubeRaster hemicubeRaster = HemicubeRaster::compute;  // the device path's (HemicubeSettings::raster)
    SolveOptions solve;
    uint64_t matrixBudgetBytes = 0;  // a full F is built only when it fits; 0: no limit
    // Progressive: a receiver no hemicube cell sees also needs a clear segment from the shooter
    // (shooting.h, a ray over the scene's BVH). Off by default: the GPU twin has no such test yet,
    // and CPU and GPU solve the same problem.
    bool fallbackRays = false;
    DirectLightOptions directLight;  // punctual lights' first shot (only when the scene has lights)
    SkyOptions sky;                  // the uniform sky's first shot (radiance 0: none)
    // Patches and elements with adaptive subdivision (element_solver.h for progressive,
    // element_gathering.h for the others): used when subdivision.threshold > 0, else the patches
    // are the elements (the solvers above).
    ElementOptions elements;
    // Extended form factors through mirrors and glass (specular_paths.h): the ray pass's
    // --max-depth and --min-weight; maxDepth 0: specular surfaces absorb (the solve sees only rho).
    SpecularPathOptions specular;
    bool useElements() const { return elements.subdivision.threshold > 0.0; }
};

struct RadiositySolution {
    SolveResult result;
    double formFactorSeconds = 0.0;  // progressive: the hemicubes of all shots
    double solveSeconds = 0.0;       // progressive: the shooting without its hemicubes
    uint64_t matrixBytes = 0;        // memory of F (or of the row cache)
    ShotBalance shotBalance;         // progressive with every row made first: the column bound's work
    DirectLightStats directLight;    // the punctual lights' shadow rays (zero without lights)
    SkyStats sky;                    // the sky's visibility rays (not added: zero)
    // E_i of the problem solved, per patch: the scene's emission plus the first shots of punctual
    // lights and the sky (rho_i H_i), so a caller can take the direct light back out of B
    // (raytrace/light/indirect_light.h). Empty with elements (ElementSolution::elementEmission holds theirs).
    std::vector<glm::dvec3> emission;
    // The part of `emission` that came through mirrors and glass (RadiosityProblem::mirroredShot): the
    // pixel pass does not follow mirrors, so --direct pixel leaves it in B. Empty: none (or elements).
    std::vector<glm::dvec3> mirroredShot;
    // With RadiositySettings::useElements(): the elements and their radiosity (result.radiosity is
    // then per patch, the area-weighted mean of its elements').
    std::shared_ptr<const ElementSolution> elements;
    // What physics allows the solution (physical_bounds.h): of the problem solved (the elements'
    // last one), with the sky's pi L where the scene is lit by the sky alone.
    RadiosityBound bound;
};

// settings.directLight, with the lights' mirror images cut as the extended form factors are
// (settings.specular: --max-depth, --min-weight; maxDepth 0: none).
DirectLightOptions directLightOptions(const RadiositySettings& settings);

// The bound of a problem of this scene solved with these settings: max E / (1 - rho_max), rho_max
// with what surfaces both mirror and diffuse pass on (physical_bounds.h), or the sky's pi L.
RadiosityBound solutionBound(const Scene& scene, const RadiosityProblem& problem, const SpecularPathOptions& specular,
                             double skyRadiance);
inline RadiosityBound solutionBound(const Scene& scene, const RadiosityProblem& problem, const RadiositySettings& settings) {
    return solutionBound(scene, problem, settings.specular, settings.sky.radiance);
}

// Patches and elements with rows from `rows` (CPU or GPU hemicubes): progressive refinement
// shoots (element_solver.h, on the CPU); Jacobi, Gauss-Seidel and direct gather with a patches x
// elements matrix (element_gathering.h) solved by `gather` (empty: the CPU solver for
// settings.solver). Throws luz::Error when the first matrix is above settings.matrixBudgetBytes.
RadiositySolution solveElements(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings,
                                ElementRowSource& rows, const ElementGatherFn& gather = {});
// What that solve gives problemFor and the element options (rows made in parallel, the cache within
// the memory budget), for callers that run the ElementStepper themselves (luz view). scene, mesh
// and the stats outlive the function; the stats and the bound (may be null) get the last call's.
ElementProblemFn elementProblemFn(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings,
                                  DirectLightStats* directStats = nullptr, SkyStats* skyStats = nullptr,
                                  RadiosityBound* bound = nullptr);
// The element options a render uses (with regatherRays over the scene's triangles).
ElementOptions elementSolveOptions(const Scene& scene, const RadiositySettings& settings);
// The same with CPU hemicubes (`--device cpu`).
RadiositySolution solveElementsCpu(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings);

// The problem the solvers see: E, rho and area from the scene, plus the punctual lights' direct
// light as a first shot (E_i += rho_i H_i, shadow rays on the CPU) when the scene has any, and
// the sky's (E_i += rho_i pi L F_i,sky, raytrace/light/sky_light.h) when sky.radiance > 0.
// surfaceView: each patch's hemicube row sum where the caller has every row (then F_i,sky = 1 -
// it, raytrace/light/sky_light.h says why); empty: the sky by rays. specularSky: the rows' sky
// through mirrors and glass (ExtendedRowParts::skyThroughSpecular; empty: none). The sky's part
// through mirrors and glass, like the punctual lights', is recorded in mirroredShot too.
RadiosityProblem radiosityProblem(const Scene& scene, const PatchMesh& mesh, const DirectLightOptions& options,
                                  DirectLightStats* stats, const SkyOptions& sky = {}, SkyStats* skyStats = nullptr,
                                  std::span<const double> surfaceView = {}, std::span<const double> specularSky = {});

// Each patch's hemicube row sum (its view of the surfaces) from a row-major n x n matrix.
std::vector<double> rowSums(std::span<const float> F, size_t n);

// The bytes of a full N x N matrix (of `channels` channels, FormFactorMatrix); throws luz::Error
// (naming the size needed and suggesting progressive refinement) when they exceed
// settings.matrixBudgetBytes. Checked before allocation.
uint64_t checkMatrixBudget(const Scene& scene, const RadiositySettings& settings, uint32_t n, uint32_t channels = 1);


// The segment test the element rows give receivers no hemicube cell falls on (shooting.h): the
// scene's, for the gathering solvers (Jacobi, Gauss-Seidel, direct), whose element matrix is those
// rows alone; without it an element of a centimetre in a shadow, which the patch's hemicube misses,
// counted as lit (the Cornell box's floor under the short block read 2x the reference in 8 x 8
// tiles). Progressive refinement re-gathers its split elements by shadow rays instead (element_split.h)
// and takes it only with settings.fallbackRays, as its device twin has no such test.
SegmentClearFn elementRowSegmentTest(const Scene& scene, const RadiositySettings& settings);

// The specular paths over each element mesh (settings.specular; null where the scene has no
// mirrors or glass), as the CPU and the device element rows take them (element_rows.h). scene
// must outlive the function.
SpecularPathsFn elementSpecularPaths(const Scene& scene, const RadiositySettings& settings);

// Throws luz::Error if the solver needs a matrix larger than the budget (naming the size).
RadiositySolution solveRadiosityCpu(const Scene& scene, const PatchMesh& mesh, const RadiositySettings& settings);

}  // namespace luz
