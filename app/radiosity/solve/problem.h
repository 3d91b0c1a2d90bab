// The radiosity system B_i = E_i + rho_i sum_j F_ij B_j as the solvers see it: per-patch exitance
// E (pi L_e for Lambertian emitters), reflectance rho and area, plus the form factors.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

struct RadiosityProblem {
    std::vector<glm::dvec3> emission;  // E_i, exitance (W/m^2 or scene units per m^2)
    std::vector<glm::dvec3> rho;       // diffuse reflectance per channel, < 1
    std::vector<double> area;          // m^2
    // The part of `emission` that is punctual light or sky reaching the patch through mirrors and
    // glass, rho_i H_mirror,i (raytrace/light/specular/mirror_lights.h's images in flat mirrors,
    // caustic_light.h's light rays through glass and curved mirrors; the sky seen in them,
    // sky_light.h's throughSpecular); empty: none. --direct pixel keeps it in the radiosity's
    // indirect part (its shadow and sky rays do not follow mirrors, indirect_light.h).
    std::vector<glm::dvec3> mirroredShot;

    size_t size() const { return area.size(); }
    // 1 for each patch that can ever shoot (it emits or reflects): the others get no row of
    // receiver factors (progressive refinement, on both devices) and never take part in a shot.
    std::vector<uint8_t> canShoot() const;
    static RadiosityProblem fromScene(const Scene& scene, const PatchMesh& mesh);
    // Direct light as a first shot: E_i += rho_i H_i, H_i the patch's mean direct irradiance (from
    // punctual lights, raytrace/light/direct_light.h). Empty: nothing changes. Throws on a size mismatch.
    // mirrored: H_i through mirrors and glass, added to E as well and recorded in mirroredShot.
    void addDirectIrradiance(std::span<const glm::dvec3> irradiance, std::span<const glm::dvec3> mirrored = {});
};

// Dense F, row-major: F[i * n + j] = F_ij, the fraction of energy leaving i that reaches j.
// Where mirrors or glass tint the light they pass on (specular_paths.h), F differs per channel:
// channels 3, channel c's n x n block at values[c n^2]. With one channel it serves all three.
struct FormFactorMatrix {
    uint32_t n = 0;
    std::vector<float> values;
    uint32_t channels = 1;  // 1 or 3
    const float* rowData(uint32_t i, int c = 0) const {
        return values.data() + (channels == 3 ? size_t(c) * n * n : 0) + size_t(i) * n;
    }
    float at(uint32_t i, uint32_t j, int c = 0) const { return rowData(i, c)[j]; }
    std::span<const float> row(uint32_t i, int c = 0) const { return {rowData(i, c), n}; }
    static size_t bytesFor(size_t n, uint32_t channels = 1) { return channels * n * n * sizeof(float); }
};

// sum_j F_ij B_j per channel (channel c of B through channel c's row).
glm::dvec3 gatherRow(const FormFactorMatrix& F, uint32_t i, const std::vector<glm::dvec3>& B);

// Computes row i of F into `row` (size n). Hemicube implementations provide one.
using FormFactorRowFn = std::function<void(uint32_t patch, std::span<float> row)>;

struct SolveOptions {
    double tolerance = 1e-3;     // residual (or unshot fraction, for progressive)
    uint32_t maxIterations = 0;  // 0: the solver's default (see solvers.h)
};

struct SolveResult {
    std::string solver;
    std::vector<glm::dvec3> radiosity;  // B_i to display (progressive: with the ambient term)
    uint32_t iterations = 0;            // sweeps, or shots for progressive
    double residual = -1.0;             // CONVENTIONS.md residual; < 0 when not computed
    double unshotFraction = -1.0;       // progressive only; < 0 otherwise
    // A bound on max |B - B*| relative to max B (physical_bounds.h): residual / (1 - q) for the
    // gathering solvers, the ambient term's largest share for progressive; < 0: none.
    double errorBound = -1.0;
    bool converged = false;
    std::string message;                // one line for the user: how it stopped
    std::vector<double> history;        // residual or unshot fraction after each iteration/shot
};

// max_i |B_i - E_i - rho_i sum_j F_ij B_j| / max_i B_i over channels (CONVENTIONS.md).
double residual(const FormFactorMatrix& F, const RadiosityProblem& problem, const std::vector<glm::dvec3>& B);

// q = max_i max_c rho_i,c sum_j F^c_ij, the infinity norm of diag(rho) F: no patch reflects more
// than this fraction of what reaches it back into the scene. When q < 1 the error of any B is
// bounded by its residual: |B - B*|_inf <= |E + rho F B - B|_inf / (1 - q) (Neumann series of
// (I - diag(rho) F)^-1). Near rho = 1 that factor is large (1000 at rho = 0.999), so a residual
// below the tolerance says little about the error; the iterative solvers stop on this bound.
double reflectedFractionBound(const FormFactorMatrix& F, const RadiosityProblem& problem);
// The same from F's row sums (sum_j F_ij per patch), where F itself stays on the device; per channel
// (rowSums[c n + i]) where F has three (channels 3).
double reflectedFractionBound(const std::vector<double>& rowSums, const RadiosityProblem& problem, uint32_t channels = 1);

// The bound above as a factor, 1 / (1 - q); infinity when q >= 1 (no bound).
inline double errorBoundFactor(double q) { return q < 1.0 ? 1.0 / (1.0 - q) : INFINITY; }
// residual / (1 - q), relative to max B like the residual (0 when the residual is 0).
inline double errorBound(double residual, double q) { return residual == 0.0 ? 0.0 : residual * errorBoundFactor(q); }

// Unshot power over emitted power, both summed over channels.
double unshotFraction(const RadiosityProblem& problem, const std::vector<glm::dvec3>& unshot);

}  // namespace luz
