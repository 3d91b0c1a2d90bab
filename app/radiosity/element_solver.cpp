// Progressive refinement over patches and elements, with adaptive subdivision (see element_solver.h).
#include "radiosity/element_solver.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "radiosity/solvers.h"
#include "radiosity/vertex_radiosity.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;

double power(const glm::dvec3& b, double area) { return (b.x + b.y + b.z) * area; }

class ElementShooter {
public:
    ElementShooter(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                   const SolveOptions& solve, const ElementOptions& options, ElementSolution& out)
        : patches_(patches), rows_(rows), problemFor_(problemFor), solve_(solve), options_(options), out_(out),
          e_(out.elements) {
        e_ = makeElements(patches);
        element_ = problemFor_(e_.mesh);
        rows_.reset(e_);
        const uint32_t n = e_.patchCount();
        received_.assign(e_.size(), glm::dvec3(0.0));
        shot_.assign(n, glm::dvec3(0.0));
        patchProblem();
        unshot_ = patch_.emission;
        limit_ = solve.maxIterations ? solve.maxIterations : uint64_t(kDefaultShotsPerPatch) * std::max(n, 1u);
    }

    void run() {
        shootToConvergence();
        for (uint32_t pass = 0; pass < options_.maxPasses; ++pass) {
            if (!refine()) break;
            ++out_.passes;
            shootToConvergence();
        }
        finish();
    }

private:
    // Patch-level E, rho, area: area-weighted means of the elements (rho: of the patch's material).
    void patchProblem() {
        const uint32_t n = e_.patchCount();
        patch_.emission.assign(n, glm::dvec3(0.0));
        patch_.rho.assign(n, glm::dvec3(0.0));
        patch_.area.assign(n, 0.0);
        for (uint32_t p = 0; p < n; ++p) {
            for (uint32_t i = e_.first[p]; i < e_.first[p + 1]; ++i) {
                patch_.emission[p] += element_.emission[i] * element_.area[i];
                patch_.rho[p] += element_.rho[i] * element_.area[i];
                patch_.area[p] += element_.area[i];
            }
            if (patch_.area[p] > 0.0) {
                patch_.emission[p] /= patch_.area[p];
                patch_.rho[p] /= patch_.area[p];
            }
        }
    }

    const float* rowFor(uint32_t shooter) {
        if (auto it = cache_.find(shooter); it != cache_.end()) return it->second.data();
        const size_t n = e_.size();
        const size_t maxRows = std::max<size_t>(1, options_.cacheBytes / (std::max<size_t>(n, 1) * sizeof(float)));
        std::vector<uint32_t> batch{shooter};
        if (options_.prefetch > 1 && cache_.size() + options_.prefetch <= maxRows) {
            // The next uncached shooters by unshot power: most shoot soon, and rows are made in parallel.
            std::vector<std::pair<double, uint32_t>> candidates;
            for (uint32_t p = 0; p < e_.patchCount(); ++p)
                if (p != shooter && !cache_.contains(p)) candidates.push_back({power(unshot_[p], patch_.area[p]), p});
            const size_t extra = std::min(candidates.size(), size_t(options_.prefetch - 1));
            std::partial_sort(candidates.begin(), candidates.begin() + long(extra), candidates.end(), std::greater<>());
            for (size_t k = 0; k < extra; ++k) batch.push_back(candidates[k].second);
        }
        std::vector<float> all(batch.size() * n);
        makeRows(batch, all);
        if (cache_.size() + batch.size() > maxRows) cache_.clear();  // full: start again (rows stay valid)
        for (size_t k = 0; k < batch.size(); ++k)
            cache_[batch[k]].assign(all.begin() + long(k * n), all.begin() + long((k + 1) * n));
        return cache_.at(shooter).data();
    }

    void makeRows(std::span<const uint32_t> shooters, std::span<float> out) {
        const auto t0 = Clock::now();
        rows_.rows(shooters, out);
        out_.rowSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
        out_.rowsMade += shooters.size();
    }

    void shootToConvergence() {
        while (true) {
            fraction_ = unshotFraction(patch_, unshot_);
            history_.push_back(fraction_);
            if (!(fraction_ >= solve_.tolerance) || shots_ >= limit_) return;
            uint32_t shooter = 0;
            double best = -1.0;
            for (uint32_t p = 0; p < e_.patchCount(); ++p)
                if (const double w = power(unshot_[p], patch_.area[p]); w > best) best = w, shooter = p;
            if (!(best > 0.0)) return;
            const float* row = rowFor(shooter);
            const glm::dvec3 shot = unshot_[shooter];
            unshot_[shooter] = glm::dvec3(0.0);
            shot_[shooter] += shot;
            for (uint32_t i = 0; i < e_.size(); ++i) {
                if (row[i] == 0.0f) continue;
                const glm::dvec3 dB = element_.rho[i] * shot * double(row[i]);
                received_[i] += dB;
                const uint32_t p = e_.parent[i];
                unshot_[p] += dB * (element_.area[i] / patch_.area[p]);
            }
            ++shots_;
        }
    }

    // One subdivision pass; false when nothing was split.
    bool refine() {
        // What the split rule measures: B with each patch's mean reflectance, so a textured
        // element's own texture mean (which the raster pass shows as texels anyway) is no variation.
        std::vector<glm::dvec3> b(e_.size());
        for (size_t i = 0; i < b.size(); ++i) {
            const glm::dvec3 rho = patch_.rho[e_.parent[i]];
            b[i] = element_.emission[i];
            for (int c = 0; c < 3; ++c)
                if (element_.rho[i][c] > 0.0) b[i][c] += rho[c] * received_[i][c] / element_.rho[i][c];
        }
        const std::vector<uint8_t> split = elementsToSplit(e_, b, element_.emission, options_.subdivision);
        const size_t count = size_t(std::count(split.begin(), split.end(), uint8_t(1)));
        if (count == 0) return false;
        out_.elementsSplit += count;
        // Each patch's radiosity before the split (its elements' E + received, area mean).
        const std::vector<glm::dvec3> before = patchTotals();
        // Irradiance H = received / rho, and its Gouraud interpolant, carried to the new vertices.
        std::vector<glm::dvec3> oldH(received_.size());
        for (size_t i = 0; i < oldH.size(); ++i)
            for (int c = 0; c < 3; ++c)
                oldH[i][c] = element_.rho[i][c] > 0.0 ? received_[i][c] / element_.rho[i][c] : 0.0;
        std::vector<glm::dvec3> interpolant = vertexRadiosity(e_.mesh, oldH);
        std::vector<SplitVertex> made;
        const std::vector<uint32_t> origin = splitElements(e_, split, &made);
        interpolant.resize(e_.mesh.vertices.size());
        for (const SplitVertex& v : made) {
            glm::dvec3 sum(0.0);
            for (uint32_t k = 0; k < v.count; ++k) sum += interpolant[v.from[k]];
            interpolant[v.vertex] = sum / double(v.count);
        }
        element_ = problemFor_(e_.mesh);
        rows_.reset(e_);
        cache_.clear();
        const size_t n = e_.size();
        std::vector<glm::dvec3> h(n);
        std::vector<uint8_t> child(n, 0);
        for (size_t i = 0; i < n; ++i) {
            h[i] = oldH[origin[i]];
            child[i] = split[origin[i]];
        }
        regather(child, origin, oldH, interpolant, h);
        received_.resize(n);
        for (size_t i = 0; i < n; ++i) received_[i] = element_.rho[i] * h[i];
        patchProblem();
        const std::vector<glm::dvec3> after = patchTotals();
        for (uint32_t p = 0; p < e_.patchCount(); ++p) unshot_[p] += after[p] - before[p];
        return true;
    }

    std::vector<glm::dvec3> patchTotals() const {
        std::vector<glm::dvec3> out(e_.patchCount(), glm::dvec3(0.0));
        for (size_t i = 0; i < e_.size(); ++i)
            out[e_.parent[i]] += (element_.emission[i] + received_[i]) * (element_.area[i] / patch_.area[e_.parent[i]]);
        return out;
    }

    // Irradiance of the children (see element_solver.h); h holds the parents' on entry.
    void regather(const std::vector<uint8_t>& child, const std::vector<uint32_t>& origin,
                  const std::vector<glm::dvec3>& oldH, const std::vector<glm::dvec3>& interpolant,
                  std::vector<glm::dvec3>& h) {
        const size_t n = e_.size();
        std::vector<std::pair<double, uint32_t>> shooters;
        double total = 0.0;
        for (uint32_t p = 0; p < e_.patchCount(); ++p)
            if (const double w = power(shot_[p], patch_.area[p]); w > 0.0) shooters.push_back({w, p}), total += w;
        std::sort(shooters.begin(), shooters.end(), std::greater<>());
        std::vector<uint32_t> chosen;
        double covered = 0.0;
        for (const auto& [w, p] : shooters) {
            if (covered >= options_.regatherCover * total || chosen.size() >= options_.maxRegatherShooters) break;
            chosen.push_back(p);
            covered += w;
        }
        std::vector<glm::dvec3> gathered(n, glm::dvec3(0.0));
        const size_t batch = 32;
        std::vector<float> rows;
        for (size_t k0 = 0; k0 < chosen.size(); k0 += batch) {
            const std::span<const uint32_t> part(chosen.data() + k0, std::min(batch, chosen.size() - k0));
            rows.resize(part.size() * n);
            makeRows(part, rows);
            out_.regatherRows += part.size();
            for (size_t k = 0; k < part.size(); ++k) {
                const float* row = rows.data() + k * n;
                const glm::dvec3 s = shot_[part[k]];
                for (size_t i = 0; i < n; ++i)
                    if (child[i]) gathered[i] += s * double(row[i]);
            }
        }
        std::vector<glm::dvec3> interpolated(n);
        std::vector<double> shape(n);
        // Children are consecutive, four per split element.
        for (size_t i = 0; i < n;) {
            if (!child[i]) {
                ++i;
                continue;
            }
            size_t end = i;
            while (end < n && child[end] && origin[end] == origin[i]) ++end;
            // Per child: the interpolant's mean over its corners (its value at the child's centre).
            glm::dvec3 mean(0.0), smooth(0.0);
            double area = 0.0;
            for (size_t c = i; c < end; ++c) {
                const Patch& p = e_.mesh.patches[c];
                glm::dvec3 v(0.0);
                for (uint32_t k = 0; k < p.cornerCount; ++k) v += interpolant[p.corners[k]];
                interpolated[c] = v / double(p.cornerCount);
                mean += gathered[c] * element_.area[c];
                smooth += interpolated[c] * element_.area[c];
                area += element_.area[c];
            }
            if (area > 0.0) mean /= area, smooth /= area;
            const glm::dvec3 parent = oldH[origin[i]];
            for (int ch = 0; ch < 3; ++ch) {
                // The part of the parent's light the chosen shooters did not send varies as the
                // interpolant does; theirs as their new rows say.
                const double rest = parent[ch] > 0.0 ? std::clamp(1.0 - mean[ch] / parent[ch], 0.0, 1.0) : 0.0;
                double positive = 0.0;
                bool additive = true;
                for (size_t c = i; c < end; ++c) {
                    shape[c] = parent[ch] + (gathered[c][ch] - mean[ch]) + rest * (interpolated[c][ch] - smooth[ch]);
                    additive = additive && shape[c] >= 0.0;
                    positive += std::max(shape[c], 0.0) * element_.area[c];
                }
                // A channel that would go negative somewhere: the clipped shape, scaled to the mean.
                const double scale = positive > 0.0 ? parent[ch] * area / positive : 0.0;
                for (size_t c = i; c < end; ++c)
                    h[c][ch] = additive ? shape[c] : positive > 0.0 ? std::max(shape[c], 0.0) * scale : parent[ch];
            }
            i = end;
        }
    }

    void finish() {
        const glm::dvec3 ambient = ambientRadiosity(patch_, unshot_);
        const size_t n = e_.size();
        out_.elementRadiosity.resize(n);
        out_.elementEmission = element_.emission;
        std::vector<glm::dvec3> patchB(e_.patchCount(), glm::dvec3(0.0));
        for (size_t i = 0; i < n; ++i) {
            out_.elementRadiosity[i] = element_.emission[i] + received_[i] + element_.rho[i] * ambient;
            patchB[e_.parent[i]] += out_.elementRadiosity[i] * (element_.area[i] / patch_.area[e_.parent[i]]);
        }
        SolveResult& r = out_.result;
        r.solver = "progressive";
        r.radiosity = std::move(patchB);
        r.iterations = uint32_t(std::min<uint64_t>(shots_, UINT32_MAX));
        r.history = history_;
        r.unshotFraction = fraction_;
        describeStop(r, solve_.tolerance, "unshot fraction", fraction_);
    }

    const PatchMesh& patches_;
    ElementRowSource& rows_;
    const ElementProblemFn& problemFor_;
    SolveOptions solve_;
    ElementOptions options_;
    ElementSolution& out_;
    ElementMesh& e_;
    RadiosityProblem element_, patch_;
    std::vector<glm::dvec3> received_, unshot_, shot_;
    std::unordered_map<uint32_t, std::vector<float>> cache_;
    std::vector<double> history_;
    uint64_t shots_ = 0, limit_ = 0;
    double fraction_ = 0.0;
};

}  // namespace

ElementSolution solveElements(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                              const SolveOptions& solve, const ElementOptions& options) {
    ElementSolution out;
    ElementShooter(patches, rows, problemFor, solve, options, out).run();
    return out;
}

}  // namespace luz
