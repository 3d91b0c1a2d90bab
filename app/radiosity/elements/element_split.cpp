// A subdivision pass that keeps the light already found (see element_split.h).
#include "radiosity/elements/element_split.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "radiosity/form_factors/ray_factors.h"
#include "radiosity/mesh/subdivision.h"
#include "radiosity/mesh/vertex_radiosity.h"

namespace luz {
namespace {

// By magnitude per channel: a split's correction can leave a patch negative unshot radiosity.
double power(const glm::dvec3& b, double area) { return (std::abs(b.x) + std::abs(b.y) + std::abs(b.z)) * area; }

// Each patch's radiosity without the ambient term: its elements' E + received, area mean.
std::vector<glm::dvec3> patchTotals(const ElementLight& l) {
    std::vector<glm::dvec3> out(l.elements.patchCount(), glm::dvec3(0.0));
    for (size_t i = 0; i < l.elements.size(); ++i)
        out[l.elements.parent[i]] +=
            (l.element.emission[i] + l.received[i]) * (l.element.area[i] / l.patch.area[l.elements.parent[i]]);
    return out;
}

// out[i] += sent * F_i per channel for every element (which null) or those listed, F a row of one
// channel (n) or three (3 n: ElementRowSource::channels).
void addRow(std::vector<glm::dvec3>& out, const glm::dvec3& sent, std::span<const float> row,
            const std::vector<uint32_t>* which = nullptr) {
    const size_t n = out.size();
    const uint32_t channels = row.size() == 3 * n ? 3u : 1u;
    auto add = [&](size_t i) { out[i] += sent * receiverFactor(row.data(), n, channels, i); };
    if (!which) {
        for (size_t i = 0; i < n; ++i) add(i);
        return;
    }
    for (const uint32_t i : *which) add(i);
}

// What each element has from `senders`, by their rows over the current elements.
std::vector<glm::dvec3> gatheredByRows(const ElementLight& l, std::span<const glm::dvec3> sent,
                                       const std::vector<uint32_t>& senders, ElementRowSource& rows, SplitPass& pass) {
    const size_t n = l.elements.size(), rowSize = rows.channels() * n;
    std::vector<glm::dvec3> out(n, glm::dvec3(0.0));
    const size_t batch = 32;
    std::vector<float> block;
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t k0 = 0; k0 < senders.size(); k0 += batch) {
        const std::span<const uint32_t> part(senders.data() + k0, std::min(batch, senders.size() - k0));
        block.resize(part.size() * rowSize);
        rows.rows(part, block);
        pass.regatherRows += part.size();
        for (size_t k = 0; k < part.size(); ++k) addRow(out, sent[part[k]], std::span(block).subspan(k * rowSize, rowSize));
    }
    pass.rowSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

class Regather {
public:
    Regather(const ElementLight& light, std::span<const glm::dvec3> sent, const std::vector<uint32_t>& chosen,
             ElementRowSource& rows, const ElementOptions& options, SplitPass& pass)
        : l_(light), sent_(sent), chosen_(chosen), rows_(rows), options_(options), pass_(pass) {}

    // Irradiance of the children (see element_split.h); h holds the parents' on entry,
    // oldGathered what each parent had from the chosen senders. redo: elements that are not
    // children but get the main senders' light anew too (at the first pass by rays, every
    // element's main light is then found the same way, so no step shows where split and unsplit
    // elements meet). Returns what each new element has from the chosen senders.
    std::vector<glm::dvec3> run(const std::vector<uint8_t>& child, const std::vector<uint8_t>& redo,
                                const std::vector<uint32_t>& origin, const std::vector<glm::dvec3>& oldH,
                                const std::vector<glm::dvec3>& oldGathered, const std::vector<glm::dvec3>& interpolant,
                                std::vector<glm::dvec3>& h) {
        const ElementMesh& e = l_.elements;
        const RadiosityProblem& element = l_.element;
        const size_t n = e.size();
        std::vector<uint8_t> todo(n);
        for (size_t i = 0; i < n; ++i) todo[i] = child[i] || redo[i];
        std::vector<glm::dvec3> gathered = gather(todo);
        for (size_t i = 0; i < n; ++i)
            if (!child[i] && redo[i])
                for (int ch = 0; ch < 3; ++ch)
                    h[i][ch] = gathered[i][ch] + std::max(oldH[origin[i]][ch] - oldGathered[origin[i]][ch], 0.0);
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
                const Patch& p = e.mesh.patches[c];
                glm::dvec3 v(0.0);
                for (uint32_t k = 0; k < p.cornerCount; ++k) v += interpolant[p.corners[k]];
                interpolated[c] = v / double(p.cornerCount);
                mean += gathered[c] * element.area[c];
                smooth += interpolated[c] * element.area[c];
                area += element.area[c];
            }
            if (area > 0.0) mean /= area, smooth /= area;
            const glm::dvec3 parent = oldH[origin[i]], parentGathered = oldGathered[origin[i]];
            for (int ch = 0; ch < 3; ++ch) {
                // The chosen senders' part is what their new factors say; the rest of the
                // parent's light is kept and varies as the interpolant does.
                const double other = std::max(parent[ch] - parentGathered[ch], 0.0);
                const double rest = parent[ch] > 0.0 ? std::min(other / parent[ch], 1.0) : 0.0;
                const double target = mean[ch] + other;  // the children's new area mean
                double positive = 0.0;
                bool additive = true;
                for (size_t c = i; c < end; ++c) {
                    shape[c] = gathered[c][ch] + other + rest * (interpolated[c][ch] - smooth[ch]);
                    additive = additive && shape[c] >= 0.0;
                    positive += std::max(shape[c], 0.0) * element.area[c];
                }
                // A channel that would go negative somewhere: the clipped shape, scaled to the mean.
                const double scale = positive > 0.0 ? target * area / positive : 0.0;
                for (size_t c = i; c < end; ++c)
                    h[c][ch] = additive ? shape[c] : positive > 0.0 ? std::max(shape[c], 0.0) * scale : target;
            }
            i = end;
        }
        for (size_t i = 0; i < n; ++i)
            if (!todo[i]) gathered[i] = oldGathered[origin[i]];
        return gathered;
    }

private:
    // G_c = sum_s F_c,s S_s over the chosen senders, for the flagged elements (by rays), or for
    // all (by rows).
    std::vector<glm::dvec3> gather(const std::vector<uint8_t>& flagged) {
        if (!(options_.regatherRays && l_.patches)) return gatheredByRows(l_, sent_, chosen_, rows_, pass_);
        const ElementMesh& e = l_.elements;
        const size_t n = e.size();
        std::vector<glm::dvec3> gathered(n, glm::dvec3(0.0));
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<uint32_t> which;
        for (uint32_t i = 0; i < n; ++i)
            if (flagged[i]) which.push_back(i);
        std::vector<float> factors(which.size());
        for (const uint32_t s : chosen_) {
            // Emitters cast the sharp shadows; the other senders (walls lit by them) are broad
            // and near, where a quarter of the rays does.
            const glm::dvec3 emission = l_.patch.emission[s];
            const bool emits = emission.x + emission.y + emission.z > 0.0;
            const uint32_t samples = emits ? options_.regatherSamples : std::max(1u, options_.regatherSamples / 4);
            rayReceiverFactors(*l_.patches, s, e.mesh, which, samples, options_.regatherRays, factors);
            for (size_t k = 0; k < which.size(); ++k) gathered[which[k]] += sent_[s] * double(factors[k]);
        }
        // The rays stop at mirrors and glass: what reaches the elements through them comes from
        // the senders' extended rows, by reciprocity, as in the shots (docs/extended_form_factors.md).
        const size_t rowSize = rows_.channels() * n;
        std::vector<float> specular(chosen_.size() * rowSize);
        if (!chosen_.empty() && rows_.specularRows(chosen_, specular))
            for (size_t c = 0; c < chosen_.size(); ++c)
                addRow(gathered, sent_[chosen_[c]], std::span<const float>(specular).subspan(c * rowSize, rowSize), &which);
        pass_.regatherRows += chosen_.size();
        pass_.rowSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return gathered;
    }

    const ElementLight& l_;
    std::span<const glm::dvec3> sent_;
    const std::vector<uint32_t>& chosen_;
    ElementRowSource& rows_;
    const ElementOptions& options_;
    SplitPass& pass_;
};

// The main senders: those that together sent regatherCover of all the power sent, most first,
// at most maxRegatherShooters.
std::vector<uint32_t> mainSenders(const ElementLight& l, std::span<const glm::dvec3> sent, const ElementOptions& options) {
    std::vector<std::pair<double, uint32_t>> senders;
    double total = 0.0;
    for (uint32_t p = 0; p < l.elements.patchCount(); ++p)
        if (const double w = power(sent[p], l.patch.area[p]); w > 0.0) senders.push_back({w, p}), total += w;
    std::sort(senders.begin(), senders.end(), std::greater<>());
    std::vector<uint32_t> chosen;
    double covered = 0.0;
    for (const auto& [w, p] : senders) {
        if (covered >= options.regatherCover * total || chosen.size() >= options.maxRegatherShooters) break;
        chosen.push_back(p);
        covered += w;
    }
    return chosen;
}

}  // namespace

RadiosityProblem patchProblemOf(const ElementMesh& e, const RadiosityProblem& element) {
    const uint32_t n = e.patchCount();
    RadiosityProblem patch;
    patch.emission.assign(n, glm::dvec3(0.0));
    patch.rho.assign(n, glm::dvec3(0.0));
    patch.area.assign(n, 0.0);
    for (uint32_t p = 0; p < n; ++p) {
        for (uint32_t i = e.first[p]; i < e.first[p + 1]; ++i) {
            patch.emission[p] += element.emission[i] * element.area[i];
            patch.rho[p] += element.rho[i] * element.area[i];
            patch.area[p] += element.area[i];
        }
        if (patch.area[p] > 0.0) {
            patch.emission[p] /= patch.area[p];
            patch.rho[p] /= patch.area[p];
        }
    }
    return patch;
}

std::vector<uint8_t> splitFlags(const ElementLight& l, const SubdivisionOptions& options) {
    const ElementMesh& e = l.elements;
    // What the split rule measures: B with each patch's mean reflectance, so a textured
    // element's own texture mean (which the raster pass shows as texels anyway) is no variation.
    std::vector<glm::dvec3> b(e.size());
    for (size_t i = 0; i < b.size(); ++i) {
        const glm::dvec3 rho = l.patch.rho[e.parent[i]];
        b[i] = l.element.emission[i];
        for (int c = 0; c < 3; ++c)
            if (l.element.rho[i][c] > 0.0) b[i][c] += rho[c] * l.received[i][c] / l.element.rho[i][c];
    }
    return elementsToSplit(e, b, l.element.emission, options);
}

SplitPass splitAndShare(const ElementLight& l, std::span<const glm::dvec3> sent, ElementRowSource& rows,
                        const ElementProblemFn& problemFor, const ElementOptions& options, MainLight* main) {
    SplitPass pass;
    ElementMesh& e = l.elements;
    const std::vector<uint8_t> split = splitFlags(l, options.subdivision);
    pass.elementsSplit = size_t(std::count(split.begin(), split.end(), uint8_t(1)));
    if (pass.elementsSplit == 0) return pass;
    const std::vector<glm::dvec3> before = patchTotals(l);
    // The main senders and what each element has from them, before the split.
    rows.reset(e);  // a caller's source may still be over an older mesh (a device shooter's)
    std::vector<uint32_t> chosen;
    std::vector<glm::dvec3> oldGathered;
    if (main && main->chosen) {
        chosen = main->senders;
        oldGathered = main->received;
        if (!main->tallied) {
            // What the main senders sent since the last split, by their rows over these elements.
            std::vector<uint32_t> moved;
            std::vector<glm::dvec3> delta(e.patchCount(), glm::dvec3(0.0));
            for (size_t k = 0; k < chosen.size(); ++k)
                if (sent[chosen[k]] != main->sentAtSplit[k]) {
                    moved.push_back(chosen[k]);
                    delta[chosen[k]] = sent[chosen[k]] - main->sentAtSplit[k];
                }
            const std::vector<glm::dvec3> more = gatheredByRows(l, delta, moved, rows, pass);
            for (size_t i = 0; i < oldGathered.size(); ++i) oldGathered[i] += more[i];
        }
    } else {
        chosen = mainSenders(l, sent, options);
        oldGathered = gatheredByRows(l, sent, chosen, rows, pass);
        if (main) {
            main->chosen = true;
            main->senders = chosen;
            main->isMain.assign(e.patchCount(), 0);
            for (const uint32_t s : chosen) main->isMain[s] = 1;
        }
    }
    // Irradiance H = received / rho, and its Gouraud interpolant, carried to the new vertices.
    std::vector<glm::dvec3> oldH(l.received.size());
    for (size_t i = 0; i < oldH.size(); ++i)
        for (int c = 0; c < 3; ++c)
            oldH[i][c] = l.element.rho[i][c] > 0.0 ? l.received[i][c] / l.element.rho[i][c] : 0.0;
    std::vector<glm::dvec3> interpolant = vertexRadiosity(e.mesh, oldH);
    std::vector<SplitVertex> made;
    pass.origin = splitElements(e, split, &made);
    interpolant.resize(e.mesh.vertices.size());
    for (const SplitVertex& v : made) {
        glm::dvec3 sum(0.0);
        for (uint32_t k = 0; k < v.count; ++k) sum += interpolant[v.from[k]];
        interpolant[v.vertex] = sum / double(v.count);
    }
    l.element = problemFor(e.mesh);
    rows.reset(e);
    const size_t n = e.size();
    std::vector<glm::dvec3> h(n);
    std::vector<uint8_t> child(n, 0);
    for (size_t i = 0; i < n; ++i) {
        h[i] = oldH[pass.origin[i]];
        child[i] = split[pass.origin[i]];
    }
    // With rays, every element not yet gathered by them is (a main tally's first split: all).
    const bool rays = options.regatherRays && l.patches;
    std::vector<uint8_t> redo(n, 0);
    if (rays && main)
        for (size_t i = 0; i < n; ++i) redo[i] = main->byRays.empty() || !main->byRays[pass.origin[i]];
    std::vector<glm::dvec3> gathered =
        Regather(l, sent, chosen, rows, options, pass).run(child, redo, pass.origin, oldH, oldGathered, interpolant, h);
    if (main) {
        if (rays) main->byRays.assign(n, 1);
        main->received = std::move(gathered);
        main->sentAtSplit.clear();
        for (const uint32_t s : chosen) main->sentAtSplit.push_back(sent[s]);
    }
    l.received.resize(n);
    for (size_t i = 0; i < n; ++i) l.received[i] = l.element.rho[i] * h[i];
    l.patch = patchProblemOf(e, l.element);
    const std::vector<glm::dvec3> after = patchTotals(l);
    pass.patchChange.resize(e.patchCount());
    for (uint32_t p = 0; p < e.patchCount(); ++p) pass.patchChange[p] = after[p] - before[p];
    return pass;
}

}  // namespace luz
