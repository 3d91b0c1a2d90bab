// Progressive refinement, resumable (see progressive_stepper.h).
#include "radiosity/solve/progressive_stepper.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "radiosity/solve/ambient.h"
#include "radiosity/solve/shooting/shooting.h"

namespace luz {

ProgressiveStepper::ProgressiveStepper(FormFactorRowFn receiverFn, RadiosityProblem problem, const SolveOptions& options,
                                       const ProgressiveOptions& progressive)
    : receiverFn_(std::move(receiverFn)), problem_(std::move(problem)), options_(options), progressive_(progressive) {
    const uint32_t n = uint32_t(problem_.size());
    if (progressive.channels != 1 && progressive.channels != 3)
        throw Error("progressive refinement: rows of 1 or 3 channels, not " + std::to_string(progressive.channels));
    limit_ = options.maxIterations ? options.maxIterations : uint64_t(kDefaultShotsPerPatch) * std::max(n, 1u);
    rowSize_ = size_t(progressive.channels) * n;
    maxCachedRows_ = std::min<size_t>(n, progressive.cacheBytes / (std::max<size_t>(rowSize_, 1) * sizeof(float)));
    scratch_.resize(rowSize_);
    everMade_.assign(n, 0);
    landing_.assign(n, kLandingUnknown);
    restart();
}

void ProgressiveStepper::restart() {
    B_ = problem_.emission;
    unshot_ = problem_.emission;
    shots_ = 0;
    history_.clear();
    fraction_ = luz::unshotFraction(problem_, unshot_);
    history_.push_back(fraction_);
    done_ = !(fraction_ >= options_.tolerance && shots_ < limit_);
}

void ProgressiveStepper::setEmission(std::vector<glm::dvec3> emission) {
    if (emission.size() != problem_.size()) throw Error("progressive refinement: emission for the wrong patch count");
    problem_.emission = std::move(emission);
    restart();
}

uint32_t ProgressiveStepper::step(uint32_t maxShots, Clock::time_point deadline) {
    const uint32_t before = shots_;
    while (!done_ && shots_ - before < maxShots) {
        shoot();
        if (Clock::now() >= deadline) break;
    }
    return shots_ - before;
}

const float* ProgressiveStepper::rowFor(uint32_t shooter) {
    const uint32_t n = uint32_t(problem_.size());
    const auto rowStart = Clock::now();
    const float* row;
    auto note = [&](uint32_t patch) {
        ++rowsMade_;
        if (everMade_[patch]) ++rowsRemade_;
        everMade_[patch] = 1;
    };
    if (auto it = cache_.find(shooter); it != cache_.end()) {
        row = it->second.data();
    } else if (progressive_.prefetch > 1 && cache_.size() + progressive_.prefetch <= maxCachedRows_) {
        // A miss: compute the shooter's row and those of the next uncached patches by unshot
        // power in parallel. Rows do not depend on the order they are made in, and the shooting
        // order is unchanged, so the result is the same; most of them shoot soon after.
        std::vector<std::pair<double, uint32_t>> candidates;
        for (uint32_t i = 0; i < n; ++i)
            if (i != shooter && !cache_.contains(i))
                candidates.push_back({(unshot_[i].x + unshot_[i].y + unshot_[i].z) * problem_.area[i], i});
        const size_t extra = std::min(candidates.size(), size_t(progressive_.prefetch - 1));
        std::partial_sort(candidates.begin(), candidates.begin() + long(extra), candidates.end(),
                          [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
        std::vector<uint32_t> batch{shooter};
        for (size_t k = 0; k < extra; ++k) batch.push_back(candidates[k].second);
        std::vector<std::vector<float>> rows(batch.size(), std::vector<float>(rowSize_));
        tbb::parallel_for(size_t(0), batch.size(), [&](size_t k) { receiverFn_(batch[k], rows[k]); });
        for (size_t k = 0; k < batch.size(); ++k) {
            note(batch[k]);
            cache_.emplace(batch[k], std::move(rows[k]));
        }
        row = cache_.at(shooter).data();
    } else {
        receiverFn_(shooter, scratch_);
        note(shooter);
        if (cache_.size() < maxCachedRows_) row = cache_.emplace(shooter, scratch_).first->second.data();
        else row = scratch_.data();
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - rowStart).count();
    rowSeconds_ += seconds;
    if (progressive_.rowSeconds) *progressive_.rowSeconds += seconds;
    return row;
}

void ProgressiveStepper::shoot() {
    const uint32_t n = uint32_t(problem_.size());
    // The shooter: most unshot power (summed over channels).
    uint32_t shooter = 0;
    double best = -1.0;
    for (uint32_t i = 0; i < n; ++i) {
        const double power = (unshot_[i].x + unshot_[i].y + unshot_[i].z) * problem_.area[i];
        if (power > best) best = power, shooter = i;
    }
    if (!(best > 0.0)) {
        done_ = true;
        return;
    }
    const float* row = rowFor(shooter);
    const glm::dvec3 shot = unshot_[shooter];
    unshot_[shooter] = glm::dvec3(0.0);
    // dB_j = rho_j F_ji dB_i: what j gathers from the shooter's unshot radiosity. row[shooter] is
    // 0 but where the shooter sees itself in a mirror (extended form factors, shooting.h's
    // addSpecularShot): that light comes back to it as unshot.
    // Where mirrors or glass tint, each channel has its own factors (shooting.h's receiverFactor).
    const uint32_t channels = progressive_.channels;
    landing_[shooter] = landingFraction(row, problem_.area, problem_.area[shooter], channels, progressive_.rowBound);
    for (uint32_t j = 0; j < n; ++j) {
        const glm::dvec3 factor = receiverFactor(row, n, channels, j);
        if (factor == glm::dvec3(0.0)) continue;
        const glm::dvec3 dB = problem_.rho[j] * shot * factor;
        B_[j] += dB;
        unshot_[j] += dB;
    }
    ++shots_;
    fraction_ = luz::unshotFraction(problem_, unshot_);
    history_.push_back(fraction_);
    done_ = !(fraction_ >= options_.tolerance && shots_ < limit_);
}

std::vector<glm::dvec3> ProgressiveStepper::displayRadiosity() const {
    const std::vector<glm::dvec3> H = ambientIrradiance(problem_, unshot_, landing_);
    std::vector<glm::dvec3> out(B_.size());
    for (size_t i = 0; i < B_.size(); ++i) out[i] = B_[i] + problem_.rho[i] * H[i];
    return out;
}

SolveResult ProgressiveStepper::result() const {
    SolveResult r;
    r.solver = "progressive";
    r.radiosity = displayRadiosity();
    r.iterations = shots_;
    r.history = history_;
    r.unshotFraction = fraction_;
    r.errorBound = ambientShare(problem_, ambientIrradiance(problem_, unshot_, landing_), r.radiosity);
    describeStop(r, options_.tolerance, "unshot fraction", fraction_);
    return r;
}

}  // namespace luz
