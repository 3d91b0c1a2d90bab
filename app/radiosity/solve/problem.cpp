// The radiosity system: per-patch E, rho, area; residual and unshot fraction.
#include "radiosity/solve/problem.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

std::vector<uint8_t> RadiosityProblem::canShoot() const {
    std::vector<uint8_t> out(size());
    for (size_t p = 0; p < out.size(); ++p) out[p] = emission[p] != glm::dvec3(0.0) || rho[p] != glm::dvec3(0.0);
    return out;
}

RadiosityProblem RadiosityProblem::fromScene(const Scene& scene, const PatchMesh& mesh) {
    RadiosityProblem p;
    p.emission.reserve(mesh.size());
    p.rho.reserve(mesh.size());
    p.area.reserve(mesh.size());
    const bool textured = !mesh.texturing.empty();
    for (size_t i = 0; i < mesh.size(); ++i) {
        const Patch& patch = mesh.patches[i];
        const Material& m = scene.materials.at(patch.material);
        // Textured materials: the texture means over the patch (radiosity/mesh/patch_textures.h).
        const glm::vec3 emitted = textured ? mesh.texturing.emittedRadiance[i] : m.emittedRadiance;
        p.emission.push_back(glm::dvec3(emitted) * std::numbers::pi);  // Lambertian: E = pi L_e
        p.rho.push_back(glm::dvec3(textured ? mesh.texturing.reflectance[i] : m.rho));
        p.area.push_back(double(patch.area));
    }
    return p;
}

void RadiosityProblem::addDirectIrradiance(std::span<const glm::dvec3> irradiance,
                                           std::span<const glm::dvec3> mirrored) {
    if (irradiance.empty() && mirrored.empty()) return;
    if ((!irradiance.empty() && irradiance.size() != size()) || (!mirrored.empty() && mirrored.size() != size()))
        throw Error(strf("direct light: %zu irradiances and %zu through mirrors for %zu patches", irradiance.size(),
                         mirrored.size(), size()));
    for (size_t i = 0; i < irradiance.size(); ++i) emission[i] += rho[i] * irradiance[i];
    if (mirrored.empty()) return;
    if (mirroredShot.empty()) mirroredShot.assign(size(), glm::dvec3(0.0));
    for (size_t i = 0; i < size(); ++i) {
        const glm::dvec3 shot = rho[i] * mirrored[i];
        emission[i] += shot;
        mirroredShot[i] += shot;
    }
}

glm::dvec3 gatherRow(const FormFactorMatrix& F, uint32_t i, const std::vector<glm::dvec3>& B) {
    const uint32_t n = F.n;
    glm::dvec3 gathered(0.0);
    if (F.channels != 3) {
        const float* row = F.rowData(i);
        for (uint32_t j = 0; j < n; ++j) gathered += double(row[j]) * B[j];
        return gathered;
    }
    for (int c = 0; c < 3; ++c) {
        const float* row = F.rowData(i, c);
        double sum = 0.0;
        for (uint32_t j = 0; j < n; ++j) sum += double(row[j]) * B[j][c];
        gathered[c] = sum;
    }
    return gathered;
}

double residual(const FormFactorMatrix& F, const RadiosityProblem& problem, const std::vector<glm::dvec3>& B) {
    const uint32_t n = F.n;
    std::vector<double> rowResidual(n, 0.0);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 64), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t i = r.begin(); i != r.end(); ++i) {
            const glm::dvec3 gathered = gatherRow(F, i, B);
            const glm::dvec3 d = glm::abs(B[i] - problem.emission[i] - problem.rho[i] * gathered);
            rowResidual[i] = std::max({d.x, d.y, d.z});
        }
    });
    double maxB = 0.0, maxR = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        maxB = std::max({maxB, B[i].x, B[i].y, B[i].z});
        maxR = std::max(maxR, rowResidual[i]);
    }
    return maxB > 0.0 ? maxR / maxB : maxR;
}

double reflectedFractionBound(const FormFactorMatrix& F, const RadiosityProblem& problem) {
    const uint32_t n = F.n, channels = F.channels == 3 ? 3 : 1;
    std::vector<double> sums(size_t(channels) * n, 0.0);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 64), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t i = r.begin(); i != r.end(); ++i)
            for (uint32_t c = 0; c < channels; ++c) {
                const float* row = F.rowData(i, int(c));
                for (uint32_t j = 0; j < n; ++j) sums[c * n + i] += double(row[j]);
            }
    });
    return reflectedFractionBound(sums, problem, channels);
}

double reflectedFractionBound(const std::vector<double>& rowSums, const RadiosityProblem& problem, uint32_t channels) {
    double q = 0.0;
    const size_t n = channels == 3 ? rowSums.size() / 3 : rowSums.size();
    for (size_t i = 0; i < n && i < problem.size(); ++i) {
        const glm::dvec3& rho = problem.rho[i];
        if (channels == 3) {
            for (int c = 0; c < 3; ++c) q = std::max(q, rho[c] * rowSums[c * n + i]);
        } else {
            q = std::max(q, std::max({rho.x, rho.y, rho.z}) * rowSums[i]);
        }
    }
    return q;
}

double unshotFraction(const RadiosityProblem& problem, const std::vector<glm::dvec3>& unshot) {
    double emitted = 0.0, left = 0.0;
    for (size_t i = 0; i < problem.size(); ++i) {
        // |unshot|: a correction (adaptive subdivision's re-gathering) can make it negative, and
        // negative unshot light is still light to be shot.
        const glm::dvec3 e = problem.emission[i] * problem.area[i], u = glm::abs(unshot[i]) * problem.area[i];
        emitted += e.x + e.y + e.z;
        left += u.x + u.y + u.z;
    }
    return emitted > 0.0 ? left / emitted : 0.0;
}

}  // namespace luz
