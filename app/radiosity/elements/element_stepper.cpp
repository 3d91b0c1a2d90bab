// Progressive refinement over patches and elements, resumable (see element_stepper.h).
#include "radiosity/elements/element_stepper.h"

#include <algorithm>
#include <cmath>

#include "radiosity/solve/ambient.h"
#include "radiosity/elements/element_split.h"
#include "radiosity/solve/solvers.h"

namespace luz {
namespace {

// By magnitude per channel: a split's correction can leave a patch negative unshot radiosity,
// which is shot like any other (it takes back light sent before).
double power(const glm::dvec3& b, double area) { return (std::abs(b.x) + std::abs(b.y) + std::abs(b.z)) * area; }

}  // namespace

ElementStepper::ElementStepper(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                               const SolveOptions& solve, const ElementOptions& options)
    : patches_(patches), rows_(rows), problemFor_(problemFor), solve_(solve), options_(options) {
    ElementMesh& e = out_.elements;
    e = makeElements(patches);
    element_ = problemFor_(e.mesh);
    rows_.reset(e);
    const uint32_t n = e.patchCount();
    received_.assign(e.size(), glm::dvec3(0.0));
    shot_.assign(n, glm::dvec3(0.0));
    patch_ = patchProblemOf(e, element_);
    unshot_ = patch_.emission;
    landing_.assign(n, kLandingUnknown);
    fraction_ = luz::unshotFraction(patch_, unshot_);  // what a frame before the first shot shows
    limit_ = solve.maxIterations ? solve.maxIterations : uint64_t(kDefaultShotsPerPatch) * std::max(n, 1u);
}

bool ElementStepper::step(uint32_t maxShots, Clock::time_point deadline) {
    bool changed = false;
    uint32_t taken = 0;
    while (phase_ != Phase::finished && taken < maxShots) {
        if (phase_ == Phase::shooting) {
            if (!shoot()) {
                phase_ = Phase::splitting;
                continue;  // nothing was done: the pass follows at once
            }
            ++taken;
            changed = true;
        } else if (attempted_ >= options_.maxPasses || (++attempted_, !refine())) {
            phase_ = Phase::finished;
        } else {
            ++out_.passes;
            ++meshVersion_;
            phase_ = Phase::shooting;
            changed = true;
        }
        if (Clock::now() >= deadline) break;
    }
    return changed;
}

const float* ElementStepper::rowFor(uint32_t shooter) {
    if (auto it = cache_.find(shooter); it != cache_.end()) return it->second.data();
    const ElementMesh& e = out_.elements;
    const size_t n = e.size() * rows_.channels();  // a row: per channel where mirrors or glass tint
    const size_t maxRows = std::max<size_t>(1, options_.cacheBytes / (std::max<size_t>(n, 1) * sizeof(float)));
    std::vector<uint32_t> batch{shooter};
    const uint32_t prefetch = std::max(options_.prefetch, rows_.preferredBatch());  // a GPU's batch costs one submission
    if (prefetch > 1 && cache_.size() + prefetch <= maxRows) {
        // The next uncached shooters by unshot power: most shoot soon, and rows are made in parallel.
        std::vector<std::pair<double, uint32_t>> candidates;
        for (uint32_t p = 0; p < e.patchCount(); ++p)
            if (p != shooter && !cache_.contains(p)) candidates.push_back({power(unshot_[p], patch_.area[p]), p});
        const size_t extra = std::min(candidates.size(), size_t(prefetch - 1));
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

void ElementStepper::makeRows(std::span<const uint32_t> shooters, std::span<float> out) {
    const auto t0 = Clock::now();
    rows_.rows(shooters, out);
    out_.rowSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
    out_.rowsMade += shooters.size();
}

bool ElementStepper::shoot() {
    const ElementMesh& e = out_.elements;
    fraction_ = luz::unshotFraction(patch_, unshot_);
    history_.push_back(fraction_);
    if (!(fraction_ >= solve_.tolerance) || shots_ >= limit_) return false;
    uint32_t shooter = 0;
    double best = -1.0;
    for (uint32_t p = 0; p < e.patchCount(); ++p)
        if (const double w = power(unshot_[p], patch_.area[p]); w > best) best = w, shooter = p;
    if (!(best > 0.0)) return false;
    const float* row = rowFor(shooter);
    const size_t n = e.size();
    const uint32_t channels = rows_.channels();  // each channel its own factors where they tint
    auto factor = [&](size_t i) { return receiverFactor(row, n, channels, i); };
    landing_[shooter] = landingFraction(row, element_.area, patch_.area[shooter], channels, rows_.rowBound());
    const glm::dvec3 shot = unshot_[shooter];
    unshot_[shooter] = glm::dvec3(0.0);
    shot_[shooter] += shot;
    if (main_.chosen && main_.isMain[shooter])
        for (uint32_t i = 0; i < n; ++i) main_.received[i] += shot * factor(i);
    for (uint32_t i = 0; i < n; ++i) {
        const glm::dvec3 f = factor(i);
        if (f == glm::dvec3(0.0)) continue;
        const glm::dvec3 dB = element_.rho[i] * shot * f;
        received_[i] += dB;
        const uint32_t p = e.parent[i];
        unshot_[p] += dB * (element_.area[i] / patch_.area[p]);
    }
    ++shots_;
    return true;
}

bool ElementStepper::refine() {
    const ElementLight light{out_.elements, element_, patch_, received_, &patches_};
    const SplitPass pass = splitAndShare(light, shot_, rows_, problemFor_, options_, &main_);
    out_.rowsMade += pass.regatherRows;
    out_.regatherRows += pass.regatherRows;
    out_.rowSeconds += pass.rowSeconds;
    if (pass.elementsSplit == 0) return false;
    out_.elementsSplit += pass.elementsSplit;
    cache_.clear();  // its rows were over the old elements
    for (uint32_t p = 0; p < out_.elements.patchCount(); ++p) unshot_[p] += pass.patchChange[p];
    return true;
}

std::vector<glm::dvec3> ElementStepper::displayRadiosity() const {
    // The ambient irradiance of an element is its patch's (the patches shoot; ambient.h).
    const std::vector<glm::dvec3> H = ambientIrradiance(patch_, unshot_, landing_);
    const ElementMesh& e = out_.elements;
    std::vector<glm::dvec3> b(received_.size());
    for (size_t i = 0; i < b.size(); ++i)
        b[i] = element_.emission[i] + received_[i] + element_.rho[i] * H[e.parent[i]];
    return b;
}

ElementSolution ElementStepper::solution() const {
    ElementSolution out = out_;
    const ElementMesh& e = out.elements;
    if (out.passes > 0 && options_.regatherRays && options_.maxRegatherShooters > 0)
        out.directRaySamples = options_.regatherSamples;
    out.elementRadiosity = displayRadiosity();
    out.elementEmission = element_.emission;
    out.elementMirroredShot = element_.mirroredShot;
    std::vector<glm::dvec3> patchB(e.patchCount(), glm::dvec3(0.0));
    for (size_t i = 0; i < e.size(); ++i)
        patchB[e.parent[i]] += out.elementRadiosity[i] * (element_.area[i] / patch_.area[e.parent[i]]);
    SolveResult& r = out.result;
    r.solver = "progressive";
    r.radiosity = std::move(patchB);
    r.iterations = uint32_t(std::min<uint64_t>(shots_, UINT32_MAX));
    r.history = history_;
    r.unshotFraction = fraction_;
    r.errorBound = ambientShare(patch_, ambientIrradiance(patch_, unshot_, landing_), out.elementRadiosity);
    describeStop(r, solve_.tolerance, "unshot fraction", fraction_);
    return out;
}

}  // namespace luz
