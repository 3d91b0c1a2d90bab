// CPU reference of hemicube form factors (Cohen & Greenberg, "The Hemi-Cube", SIGGRAPH 1985).
#include "radiosity/form_factors/hemicube_cpu.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "shared/hemicube.h"

namespace luz {

namespace sh = luz::shared;

namespace {

constexpr uint32_t kNoPatch = std::numeric_limits<uint32_t>::max();
// With specular paths, a cell that sees the back of a transmitting surface (glass from inside, or
// a pane from behind) holds its id with this bit: light passes through such a back face, so the
// cell is continued (specular_paths.h) instead of absorbed as other back faces are.
constexpr uint32_t kBackOfGlass = 0x80000000u;
// Guard band: polygons are clipped to |right|, |up| <= kGuard * forward, so projected coordinates
// stay small (precise edge functions) while the face itself, |a|, |b| <= 1, is never touched.
constexpr float kGuard = 2.0f;
// A convex polygon gains at most one vertex per clip plane (4 + 5); a float-noisy, slightly
// non-convex one at most half its vertex count per plane (4 -> 6 -> 9 -> 13 -> 19 -> 28).
constexpr int kMaxPolygon = 32;
// A polygon whose cell-centre box is at most this many cells wide has each row's cells tested one
// by one: cheaper than searching for the span's ends, and the same cells.
constexpr int kNarrowSpan = 8;

struct Polygon {
    glm::vec3 v[kMaxPolygon];
    int n = 0;
};

// Sutherland-Hodgman against the half-space plane(v) > 0, with plane(v) = dot(coeff, v) + w.
// The crossing point of an edge is always interpolated from its inside end towards its outside
// end, so the two patches sharing an edge get bitwise the same clipped vertex.
void clipPolygon(const Polygon& in, Polygon& out, glm::vec3 coeff, float w) {
    float dist[kMaxPolygon];
    for (int k = 0; k < in.n; ++k) dist[k] = glm::dot(coeff, in.v[k]) + w;
    out.n = 0;
    for (int k = 0; k < in.n; ++k) {
        const int next = k + 1 == in.n ? 0 : k + 1;
        const bool inside = dist[k] > 0.0f;
        const bool nextInside = dist[next] > 0.0f;
        if (inside) out.v[out.n++] = in.v[k];
        if (inside != nextInside) {
            const int a = inside ? k : next;  // inside end
            const int b = inside ? next : k;  // outside end
            const float t = dist[a] / (dist[a] - dist[b]);
            out.v[out.n++] = in.v[a] + t * (in.v[b] - in.v[a]);
        }
    }
}

// The one hemicube face whose closed frustum holds every corner (hemicube frame, eye at 0), or -1
// when the corners lie in several or below the horizon. Face 0 looks along +z, faces 1..4 along
// +x, -x, +y, -y (shared/hemicube.h); ties go the way the faces' own culls send them.
int singleFace(const glm::vec3* corner, uint32_t count) {
    int face = -1;
    for (uint32_t k = 0; k < count; ++k) {
        const glm::vec3 c = corner[k];
        if (!(c.z > 0.0f) || !std::isfinite(c.x + c.y + c.z)) return -1;  // NaN: the careful path
        const float ax = std::abs(c.x), ay = std::abs(c.y);
        const int f = c.z >= ax && c.z >= ay ? 0 : ax >= ay ? (c.x > 0.0f ? 1 : 2) : (c.y > 0.0f ? 3 : 4);
        if (face >= 0 && f != face) return -1;
        face = f;
    }
    return face;
}

// Which of the eight columns from `column` pass one edge's test, fl(ea pa + et) >= 0 (inclusive)
// or > 0, as bits 0..7: the same products and sums, rounded the same way, as the one-cell test.
inline uint32_t passMask8(const float* column, float ea, float et, bool inclusive) {
    static_assert(kNarrowSpan == 8);
#if defined(__SSE2__)
    const __m128 a = _mm_set1_ps(ea), t = _mm_set1_ps(et), zero = _mm_setzero_ps();
    const __m128 e0 = _mm_add_ps(_mm_mul_ps(a, _mm_loadu_ps(column)), t);
    const __m128 e1 = _mm_add_ps(_mm_mul_ps(a, _mm_loadu_ps(column + 4)), t);
    const __m128 p0 = inclusive ? _mm_cmpge_ps(e0, zero) : _mm_cmpgt_ps(e0, zero);
    const __m128 p1 = inclusive ? _mm_cmpge_ps(e1, zero) : _mm_cmpgt_ps(e1, zero);
    return uint32_t(_mm_movemask_ps(p0)) | uint32_t(_mm_movemask_ps(p1)) << 4;
#else
    uint32_t mask = 0;
    for (int c = 0; c < kNarrowSpan; ++c) {
        const float e = ea * column[c] + et;
        mask |= uint32_t(inclusive ? e >= 0.0f : e > 0.0f) << c;
    }
    return mask;
#endif
}

// ceil and floor to int of a cell coordinate: without SSE4.1 the library's are a long inline
// sequence, and the cell-centre box takes four per polygon. Exactly std::ceil / std::floor for
// |v| < 2^20 (cell coordinates are within a few cells of the face); a NaN gives INT_MIN, as the
// conversion of std::ceil(NaN) does here, so the box comes out empty either way.
inline int ceilToInt(float v) {
    v = std::clamp(v, -1048576.0f, 1048576.0f);
    const int t = int(v);
    return float(t) < v ? t + 1 : t;
}
inline int floorToInt(float v) {
    v = std::clamp(v, -1048576.0f, 1048576.0f);
    const int t = int(v);
    return float(t) > v ? t - 1 : t;
}

}  // namespace

struct HemicubeCpu::Scratch {
    std::vector<float> depth;        // inverse distance along the cell's ray, 0 = nothing
    std::vector<uint32_t> item;      // patch id, kNoPatch for a back face or nothing
    std::vector<double> rowSum;      // per patch
    std::vector<double> coverage;    // per patch: delta form factors of every cell it covers
    std::vector<glm::vec3> vertex;   // mesh vertices in the hemicube frame (x, y, z), eye at 0
    std::vector<glm::dvec3> extended;  // per patch and channel: what arrived through specular surfaces (with SpecularPaths)
    double surfaceView = 0.0;        // the row's view of the surfaces (ExtendedRowParts)
    double specularSky = 0.0;        // the sky's share that left through specular surfaces (ExtendedRowParts)
    uint64_t rays = 0;
};

const char* hemicubeRasterName(HemicubeRaster raster) {
    return raster == HemicubeRaster::compute ? "compute" : "raster";
}

HemicubeCpu::HemicubeCpu(const PatchMesh& mesh, HemicubeSettings settings,
                         std::shared_ptr<const SpecularPaths> specular)
    : mesh_(mesh), specular_(std::move(specular)), settings_(settings) {
    const uint32_t n = settings.resolution;
    if (n < 8 || n > 4096 || n % 2 != 0)
        throw Error(strf("hemicube: resolution %u must be even and in 8..4096", n));
    if (!(settings.offsetFraction >= 0.0f) || !std::isfinite(settings.offsetFraction))
        throw Error(strf("hemicube: offset fraction %g must be finite and >= 0",
                         double(settings.offsetFraction)));
    if (mesh.size() >= size_t(kBackOfGlass)) throw Error("hemicube: too many patches");
    for (uint32_t p = 0; p < mesh.size(); ++p) {
        const Patch& patch = mesh.patches[p];
        if (uint64_t(patch.firstExtra) + patch.extraCount > mesh.extraPolygons.size())
            throw Error(strf("hemicube: patch %u's polygons are out of range", p));
        for (uint32_t k = 0; k < patch.polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(p, k);
            if (poly.cornerCount != 3 && poly.cornerCount != 4)
                throw Error(strf("hemicube: patch %u polygon %u has %u corners", p, k, poly.cornerCount));
            if (poly.patch != p) throw Error(strf("hemicube: patch %u polygon %u names patch %u", p, k, poly.patch));
            for (uint32_t c = 0; c < poly.cornerCount; ++c)
                if (poly.corners[c] >= mesh.vertices.size())
                    throw Error(strf("hemicube: patch %u corner %u is out of range", p, c));
            DrawPolygon d{poly.corners, poly.cornerCount, p, patch.normal, patch.centre};
            if (patch.extraCount > 0) {
                const glm::vec3 a = mesh.vertices[poly.corners[0]];
                glm::vec3 cr(0.0f), sum(0.0f);
                for (uint32_t c = 0; c < poly.cornerCount; ++c) sum += mesh.vertices[poly.corners[c]];
                for (uint32_t c = 1; c + 1 < poly.cornerCount; ++c)
                    cr += glm::cross(mesh.vertices[poly.corners[c]] - a, mesh.vertices[poly.corners[c + 1]] - a);
                const float len = glm::length(cr);
                if (!(len > 0.0f)) continue;  // no area: nothing to draw
                d.normal = cr / len;
                d.point = sum / float(poly.cornerCount);
            }
            polygons_.push_back(d);
        }
    }

    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec3& v : mesh.vertices) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    const float diagonal = mesh.vertices.empty() ? 0.0f : glm::length(hi - lo);
    // The eye sits just off the patch so coplanar neighbours (corners at z = -offset) fall below
    // the horizon; that needs only an offset well above the float32 rounding of coordinates
    // (16 ulps of the largest one). A fixed fraction of the scene's size alone can exceed the gap
    // to a facing patch in a big scene (1.7e-4 m in a 10 m room: the eye then jumps a 1e-4 m gap
    // and sees through the patch across it), so it is also capped at 1e-3 of the smallest
    // patch's size, far below any gap the hemicube can resolve for that patch.
    float minArea = std::numeric_limits<float>::max();
    for (const Patch& patch : mesh.patches)
        if (patch.area > 0.0f) minArea = std::min(minArea, patch.area);
    const float largest = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x), std::abs(hi.y),
                                    std::abs(hi.z), std::numeric_limits<float>::min()});
    const float roundingFloor = 16.0f * (std::nextafter(largest, INFINITY) - largest);
    eyeOffset_ = settings.offsetFraction * diagonal;
    if (!mesh.patches.empty() && minArea < std::numeric_limits<float>::max())
        eyeOffset_ = std::min(eyeOffset_, 1e-3f * std::sqrt(minArea));
    eyeOffset_ = std::max(eyeOffset_, std::min(roundingFloor, settings.offsetFraction * diagonal));
    // Where a polygon's plane passes within a few ulps of the eye, the sign of planeD (front or
    // back face) is rounding noise, and the CPU and the device round it differently; nearly
    // edge-on and microns away, such a polygon still covered a large part of the hemicube once
    // projected (an eye 7.6 um off a bolt head's cluster, 3e-9 m from the planes of a tube's
    // facets: its row summed to 0.775 on the CPU and 0.520 on the device). It subtends no
    // measurable solid angle, so neither draws it; coplanar neighbours sit at -eyeOffset, above it.
    planeEpsilon_ = roundingFloor / 4.0f;
    // Near plane for clipping only (the guard band clip already keeps forward > 0 away from the
    // eye); far below the eye offset so nothing the offset lets through is cut.
    nearPlane_ = std::max(1e-9f * diagonal, std::numeric_limits<float>::min());

    faceOffset_[0] = 0;
    for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
        const sh::uvec2 cells = sh::hemicubeFaceCells(face, n);
        faceOffset_[face + 1] = faceOffset_[face] + cells.x * cells.y;
        cellA_[face].resize(cells.x + kNarrowSpan);  // padded for the narrow spans' eight-column test
        cellB_[face].resize(cells.y);
        for (uint32_t i = 0; i < cells.x; ++i) cellA_[face][i] = sh::hemicubeCellCentre(face, i, 0, n).x;
        for (uint32_t j = 0; j < cells.y; ++j) cellB_[face][j] = sh::hemicubeCellCentre(face, 0, j, n).y;
    }
    deltaFormFactors_.resize(faceOffset_[5]);
    double sum = 0.0;
    for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
        const sh::uvec2 cells = sh::hemicubeFaceCells(face, n);
        for (uint32_t j = 0; j < cells.y; ++j)
            for (uint32_t i = 0; i < cells.x; ++i) {
                const float dff = sh::hemicubeDeltaFormFactor(face, sh::hemicubeCellCentre(face, i, j, n), n);
                deltaFormFactors_[faceOffset_[face] + j * cells.x + i] = dff;
                sum += dff;
            }
    }
    unnormalisedSum_ = sum;
    for (double& dff : deltaFormFactors_) dff /= sum;
    rowPrefix_.clear();
    for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
        const sh::uvec2 cells = sh::hemicubeFaceCells(face, n);
        prefixOffset_[face] = uint32_t(rowPrefix_.size());
        for (uint32_t j = 0; j < cells.y; ++j) {
            double running = 0.0;
            rowPrefix_.push_back(0.0);
            for (uint32_t i = 0; i < cells.x; ++i)
                rowPrefix_.push_back(running += deltaFormFactors_[faceOffset_[face] + j * cells.x + i]);
        }
    }
}

std::span<const double> HemicubeCpu::deltaFormFactors(uint32_t face) const {
    if (face >= sh::kHemicubeFaces) throw Error(strf("hemicube: no face %u", face));
    return std::span<const double>(deltaFormFactors_).subspan(
        faceOffset_[face], faceOffset_[face + 1] - faceOffset_[face]);
}

HemicubeCpu::Scratch HemicubeCpu::makeScratch() const {
    Scratch s;
    s.depth.resize(faceOffset_[5]);
    s.item.resize(faceOffset_[5]);
    s.rowSum.resize(mesh_.size());
    s.vertex.resize(mesh_.vertices.size());
    if (specular_) s.extended.resize(mesh_.size());
    return s;
}

void HemicubeCpu::formFactorRow(uint32_t patch, std::span<float> row) const {
    if (patch >= mesh_.size())
        throw Error(strf("hemicube: patch %u out of range (%zu patches)", patch, mesh_.size()));
    if (row.size() != mesh_.size())
        throw Error(strf("hemicube: row has %zu entries, expected %zu", row.size(), mesh_.size()));
    Scratch scratch = makeScratch();
    computeRow(patch, row, scratch);
}

void HemicubeCpu::formFactorRow(uint32_t patch, std::span<float> row, std::span<float> unoccluded) const {
    if (unoccluded.size() != mesh_.size())
        throw Error(strf("hemicube: unoccluded row has %zu entries, expected %zu", unoccluded.size(), mesh_.size()));
    if (patch >= mesh_.size() || row.size() != mesh_.size()) return formFactorRow(patch, row);
    Scratch scratch = makeScratch();
    scratch.coverage.assign(mesh_.size(), 0.0);
    computeRow(patch, row, scratch);
    for (size_t j = 0; j < unoccluded.size(); ++j) unoccluded[j] = float(scratch.coverage[j]);
}

void HemicubeCpu::formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded) const {
    if (row.size() != mesh_.size() || unoccluded.size() != mesh_.size())
        throw Error(strf("hemicube: rows have %zu and %zu entries, expected %zu", row.size(), unoccluded.size(),
                         mesh_.size()));
    Scratch scratch = makeScratch();
    scratch.coverage.assign(mesh_.size(), 0.0);
    computeRow(view, row, scratch);
    for (size_t j = 0; j < unoccluded.size(); ++j) unoccluded[j] = float(scratch.coverage[j]);
}

void HemicubeCpu::formFactorRow(uint32_t patch, std::span<float> row, std::span<float> unoccluded,
                                ExtendedRowParts& parts) const {
    if (patch >= mesh_.size())
        throw Error(strf("hemicube: patch %u out of range (%zu patches)", patch, mesh_.size()));
    const Patch& sender = mesh_.patches[patch];
    formFactorRow(HemicubeView{sender.centre, sender.normal, patch, patch, 1}, row, unoccluded, parts);
}

void HemicubeCpu::formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded,
                                ExtendedRowParts& parts) const {
    const size_t n = mesh_.size();
    if (row.size() != n || unoccluded.size() != n || (!parts.throughSpecular.empty() && parts.throughSpecular.size() != n) ||
        (!parts.throughSpecularChannels.empty() && parts.throughSpecularChannels.size() != 3 * n))
        throw Error(strf("hemicube: rows have %zu, %zu, %zu and %zu entries, expected %zu (and 3 x that)", row.size(),
                         unoccluded.size(), parts.throughSpecular.size(), parts.throughSpecularChannels.size(), n));
    Scratch scratch = makeScratch();
    scratch.coverage.assign(n, 0.0);
    computeRow(view, row, scratch);
    for (size_t j = 0; j < n; ++j) unoccluded[j] = float(scratch.coverage[j]);
    for (size_t j = 0; j < parts.throughSpecular.size(); ++j)
        parts.throughSpecular[j] = scratch.extended.empty() ? 0.0f : float(luminance(scratch.extended[j]));
    if (!parts.throughSpecularChannels.empty())
        for (int c = 0; c < 3; ++c)
            for (size_t j = 0; j < n; ++j)
                parts.throughSpecularChannels[c * n + j] = scratch.extended.empty() ? 0.0f : float(scratch.extended[j][c]);
    parts.surfaceView = scratch.surfaceView;
    parts.skyThroughSpecular = scratch.specularSky;
    parts.rays = scratch.rays;
}

uint32_t HemicubeCpu::channels() const { return specular_ && specular_->chromatic() ? 3u : 1u; }

std::vector<float> HemicubeCpu::formFactorMatrix(std::vector<double>* surfaceView, uint32_t channels,
                                                  std::vector<double>* specularSky) const {
    if (channels != 1 && channels != this->channels())
        throw Error(strf("hemicube: a matrix of %u channels asked of rows that have %u", channels, this->channels()));
    const size_t count = mesh_.size(), block = count * count;
    std::vector<float> matrix(channels * block);
    if (surfaceView) surfaceView->assign(count, 0.0);
    if (specularSky) specularSky->assign(count, 0.0);
    tbb::enumerable_thread_specific<Scratch> scratch([this] { return makeScratch(); });
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count), [&](const tbb::blocked_range<size_t>& r) {
        Scratch& s = scratch.local();
        for (size_t i = r.begin(); i != r.end(); ++i) {
            std::array<std::span<float>, 3> rows;
            for (uint32_t c = 0; c < channels; ++c) rows[c] = std::span<float>(matrix.data() + c * block + i * count, count);
            if (channels == 1) computeRow(uint32_t(i), rows[0], s);
            else computeChannelRows(uint32_t(i), rows, s);
            if (surfaceView) (*surfaceView)[i] = s.surfaceView;
            if (specularSky) (*specularSky)[i] = s.specularSky;
        }
    });
    return matrix;
}

void HemicubeCpu::formFactorRow(uint32_t patch, std::array<std::span<float>, 3> rows) const {
    for (uint32_t c = 0; c < channels(); ++c)
        if (rows[c].size() != mesh_.size())
            throw Error(strf("hemicube: channel %u's row has %zu entries, expected %zu", c, rows[c].size(), mesh_.size()));
    if (patch >= mesh_.size())
        throw Error(strf("hemicube: patch %u out of range (%zu patches)", patch, mesh_.size()));
    Scratch scratch = makeScratch();
    computeChannelRows(patch, rows, scratch);
}

void HemicubeCpu::computeChannelRows(uint32_t patch, std::array<std::span<float>, 3> rows, Scratch& s) const {
    computeRow(patch, rows[0], s);
    if (channels() != 3) return;
    // Each channel's row: the plain cells, the same in all three, plus its own paths.
    for (int c = 0; c < 3; ++c)
        for (size_t j = 0; j < mesh_.size(); ++j) rows[c][j] = float(s.rowSum[j] + s.extended[j][c]);
}

void HemicubeCpu::computeRow(uint32_t self, std::span<float> row, Scratch& s) const {
    const Patch& sender = mesh_.patches[self];
    computeRow(HemicubeView{sender.centre, sender.normal, self, self, 1}, row, s);
}

void HemicubeCpu::computeRow(const HemicubeView& view, std::span<float> row, Scratch& s) const {
    const uint32_t n = settings_.resolution;
    const float cell = 2.0f / float(n);

    // Hemicube frame: z = normal, x = rotated tangent, y = z x x; eye just off the surface.
    const glm::vec3 z = view.normal;
    const glm::vec3 x = sh::hemicubeTangent(z, sh::hemicubeRotation(view.rotationSeed));
    const glm::vec3 y = glm::cross(z, x);
    const glm::vec3 eye = view.centre + z * eyeOffset_;
    for (size_t v = 0; v < mesh_.vertices.size(); ++v) {
        const glm::vec3 p = mesh_.vertices[v] - eye;
        s.vertex[v] = glm::vec3(glm::dot(p, x), glm::dot(p, y), glm::dot(p, z));
    }
    std::fill(s.depth.begin(), s.depth.end(), 0.0f);
    std::fill(s.item.begin(), s.item.end(), kNoPatch);

    // Face axes in the hemicube frame (signed permutations, so dot() with them is exact).
    glm::vec3 right[5], up[5], forward[5];
    for (uint32_t f = 0; f < sh::kHemicubeFaces; ++f) {
        right[f] = sh::hemicubeFaceRight(f);
        up[f] = sh::hemicubeFaceUp(f);
        forward[f] = sh::hemicubeFaceForward(f);
    }

    Polygon polyA, polyB;
    for (const DrawPolygon& patch : polygons_) {
        const uint32_t j = patch.patch;
        if (j - view.skipFirst < view.skipCount) continue;  // the sender's own (unsigned: j >= skipFirst)
        // Plane of polygon j relative to the eye: dot(n_j, p - eye) = planeD for p on it.
        const float planeD = glm::dot(patch.normal, patch.point - eye);
        if (!(std::abs(planeD) > planeEpsilon_)) continue;  // plane through the eye (or NaN): no solid angle
        const bool backFace = planeD > 0.0f;  // the eye is behind patch j: it absorbs
        const uint32_t itemId = !backFace ? j
                                : specular_ && specular_->transmits(j) ? j | kBackOfGlass
                                : kNoPatch;

        glm::vec3 corner[4];
        float maxZ = -std::numeric_limits<float>::max();
        for (uint32_t k = 0; k < patch.cornerCount; ++k) {
            corner[k] = s.vertex[patch.corners[k]];
            maxZ = std::max(maxZ, corner[k].z);
        }
        if (maxZ <= 0.0f) continue;  // under the sender's tangent plane: no face sees it
        const glm::vec3 normalFrame(glm::dot(patch.normal, x), glm::dot(patch.normal, y),
                                    glm::dot(patch.normal, z));

        // Most polygons are small and lie in one face's frustum: draw only that face. The other
        // faces' culls below would reject such a polygon anyway (the regions are the same closed
        // tests), so this changes no cell, only the work.
        uint32_t firstFace = 0, endFace = sh::kHemicubeFaces;
        if (const int only = singleFace(corner, patch.cornerCount); only >= 0) {
            firstFace = uint32_t(only);
            endFace = firstFace + 1;
        }
        for (uint32_t face = firstFace; face < endFace; ++face) {
            const float lowerB = face == sh::kHemicubeTopFace ? -1.0f : 0.0f;
            // Face space (right, up, forward) and a cheap cull: all corners outside one plane of
            // the face's frustum (cell centres are strictly inside it).
            polyA.n = int(patch.cornerCount);
            bool allBehind = true, allRight = true, allLeft = true, allAbove = true, allBelow = true;
            bool needNear = false, needGuard = false;
            for (uint32_t k = 0; k < patch.cornerCount; ++k) {
                const glm::vec3 c(glm::dot(corner[k], right[face]), glm::dot(corner[k], up[face]),
                                  glm::dot(corner[k], forward[face]));
                polyA.v[k] = c;
                allBehind = allBehind && c.z <= nearPlane_;
                allRight = allRight && c.x >= c.z;
                allLeft = allLeft && c.x <= -c.z;
                allAbove = allAbove && c.y >= c.z;
                allBelow = allBelow && c.y <= lowerB * c.z;
                needNear = needNear || c.z <= nearPlane_;
                needGuard = needGuard || std::abs(c.x) >= kGuard * c.z || std::abs(c.y) >= kGuard * c.z;
            }
            if (allBehind || allRight || allLeft || allAbove || allBelow) continue;

            Polygon* poly = &polyA;
            Polygon* spare = &polyB;
            if (needNear) {
                clipPolygon(*poly, *spare, glm::vec3(0.0f, 0.0f, 1.0f), -nearPlane_);
                std::swap(poly, spare);
            }
            if (needGuard) {
                const glm::vec3 planes[4] = {{-1.0f, 0.0f, kGuard}, {1.0f, 0.0f, kGuard},
                                             {0.0f, -1.0f, kGuard}, {0.0f, 1.0f, kGuard}};
                for (const glm::vec3& plane : planes) {
                    if (poly->n < 3) break;
                    clipPolygon(*poly, *spare, plane, 0.0f);
                    std::swap(poly, spare);
                }
            }
            if (poly->n < 3) continue;

            // Project to face coordinates (a, b) = (right, up) / forward; drop repeated points.
            glm::vec2 q[kMaxPolygon];
            int m = 0;
            for (int k = 0; k < poly->n; ++k) {
                const glm::vec2 p(poly->v[k].x / poly->v[k].z, poly->v[k].y / poly->v[k].z);
                if (m == 0 || p != q[m - 1]) q[m++] = p;
            }
            while (m > 1 && q[m - 1] == q[0]) --m;
            if (m < 3) continue;
            glm::vec2 lo = q[0], hi = q[0];
            for (int k = 1; k < m; ++k) {
                lo = glm::min(lo, q[k]);
                hi = glm::max(hi, q[k]);
            }
            // Cells whose centres lie in the bounding box, widened by 1/64 of a cell. Nearly all
            // polygons of a big model cover no cell centre (73 % of those in front of a hemicube
            // on a 30 000-triangle assembly) and leave here. A centre further out than that can
            // pass every edge test only by rounding, for a sliver whose edges at its extreme
            // corner lie within 0.1 degree of the row or column (see docs/cad_assemblies.md).
            const sh::uvec2 cells = sh::hemicubeFaceCells(face, n);
            constexpr float kSlack = 1.0f / 64.0f;
            const int i0 = std::max(0, ceilToInt((lo.x + 1.0f) / cell - 0.5f - kSlack));
            const int i1 = std::min(int(cells.x) - 1, floorToInt((hi.x + 1.0f) / cell - 0.5f + kSlack));
            const int j0 = std::max(0, ceilToInt((lo.y - lowerB) / cell - 0.5f - kSlack));
            const int j1 = std::min(int(cells.y) - 1, floorToInt((hi.y - lowerB) / cell - 0.5f + kSlack));
            if (i0 > i1 || j0 > j1) continue;

            double area2 = 0.0;
            for (int k = 0; k < m; ++k) {
                const glm::vec2 a = q[k], b = q[k + 1 == m ? 0 : k + 1];
                area2 += double(a.x) * double(b.y) - double(b.x) * double(a.y);
            }
            if (area2 == 0.0) continue;
            const float orient = area2 > 0.0 ? 1.0f : -1.0f;

            // Edge functions from each edge's lexicographically smaller end, so a shared edge is
            // bitwise the same line (negated) for both patches; a cell centre exactly on it goes
            // to the patch whose inside lies left of the canonical direction.
            float edgeA[kMaxPolygon], edgeB[kMaxPolygon], edgeC[kMaxPolygon];
            bool inclusive[kMaxPolygon];
            for (int k = 0; k < m; ++k) {
                glm::vec2 p0 = q[k], p1 = q[k + 1 == m ? 0 : k + 1];
                float sign = orient;
                if (p1.x < p0.x || (p1.x == p0.x && p1.y < p0.y)) {
                    std::swap(p0, p1);
                    sign = -sign;
                }
                const float a = p0.y - p1.y, b = p1.x - p0.x;
                const float c = -(a * p0.x + b * p0.y);
                edgeA[k] = sign * a;
                edgeB[k] = sign * b;
                edgeC[k] = sign * c;
                inclusive[k] = sign > 0.0f;
            }

            // Inverse depth 1/t along the ray (a, b, 1): t = planeD / dot(n_j, dir) is exact
            // distance to the patch's plane in units of the ray's forward length, so 1/t is
            // affine in (a, b) and positive in front of the eye for either side of the patch.
            const glm::vec3 nFace(glm::dot(normalFrame, right[face]), glm::dot(normalFrame, up[face]),
                                  glm::dot(normalFrame, forward[face]));
            const float wa = nFace.x / planeD, wb = nFace.y / planeD, wc = nFace.z / planeD;

            const float* cellA = cellA_[face].data();
            float* depth = s.depth.data() + faceOffset_[face];
            uint32_t* item = s.item.data() + faceOffset_[face];
            const double* rowPrefix = rowPrefix_.data() + prefixOffset_[face];
            // Where each edge crosses a cell row, in cell-column units, is affine in the row's
            // coordinate: a first guess for the wide rows' search, made without a division.
            float guessSlope[kMaxPolygon], guessOffset[kMaxPolygon];
            for (int k = 0; k < m; ++k) {
                const float inverse = edgeA[k] != 0.0f ? 1.0f / edgeA[k] : 0.0f;
                guessSlope[k] = -edgeB[k] * inverse / cell;
                guessOffset[k] = (1.0f - edgeC[k] * inverse) / cell - 0.5f;
            }
            const bool narrow = i1 - i0 < kNarrowSpan;
            float rowTerm[kMaxPolygon];
            for (int jj = j0; jj <= j1; ++jj) {
                const float pb = cellB_[face][jj];
                for (int k = 0; k < m; ++k) rowTerm[k] = edgeB[k] * pb + edgeC[k];
                // The cells of this row inside every edge, as a span: each edge's test,
                // fl(edgeA pa + rowTerm) >= 0 (or > 0), is monotone in pa because rounding is, so
                // the cells passing it are a prefix or a suffix of the row and their intersection
                // is one interval; the span holds exactly the cells a test of every cell would pass
                // (the device's fragment test is that per-cell test).
                auto pass = [&](int k, int ii) {
                    const float e = edgeA[k] * cellA[ii] + rowTerm[k];
                    return inclusive[k] ? e >= 0.0f : e > 0.0f;
                };
                int lo = i0, hi = i1;
                if (narrow) {
                    // A box a few cells wide (nearly every polygon that covers a cell centre on a
                    // big model): test each cell against every edge, without branches, as a bit
                    // mask; its lowest and highest bits are the span. cellA_ is padded, so the
                    // eight columns from i0 exist; the mask drops those past i1.
                    uint32_t inside = (2u << (i1 - i0)) - 1u;
                    for (int k = 0; k < m && inside != 0; ++k)
                        inside &= passMask8(cellA + i0, edgeA[k], rowTerm[k], inclusive[k]);
                    if (inside == 0) continue;
                    lo = i0 + std::countr_zero(inside);
                    hi = i0 + 31 - std::countl_zero(inside);
                }
                // Wider: each edge's end of the span is found from the real crossing, then moved
                // cell by cell with the exact test.
                for (int k = 0; k < m && lo <= hi && !narrow; ++k) {
                    if (edgeA[k] == 0.0f) {
                        if (!pass(k, lo)) hi = lo - 1;  // the same for every cell of the row
                        continue;
                    }
                    const bool suffix = edgeA[k] > 0.0f;  // passing cells are a suffix, else a prefix
                    if (pass(k, suffix ? lo : hi)) continue;  // the whole span passes: nothing moves
                    // First guess: the cell nearest the real crossing, clamped to [lo, hi].
                    const float crossing = guessSlope[k] * pb + guessOffset[k];
                    int guess = std::isfinite(crossing) ? int(std::clamp(crossing, float(lo - 1), float(hi + 1))) : lo;
                    guess = std::clamp(guess, lo, hi);
                    if (suffix) {  // find the suffix's first cell
                        int first = guess;
                        while (first > lo && pass(k, first - 1)) --first;
                        while (first <= hi && !pass(k, first)) ++first;
                        lo = first;
                    } else {  // the prefix's last cell
                        int last = guess;
                        while (last < hi && pass(k, last + 1)) ++last;
                        while (last >= lo && !pass(k, last)) --last;
                        hi = last;
                    }
                }
                if (lo > hi) continue;
                const float wRow = wb * pb + wc;
                float* depthRow = depth + size_t(jj) * cells.x;
                uint32_t* itemRow = item + size_t(jj) * cells.x;
                if (!s.coverage.empty() && !backFace) {
                    const double* prefix = rowPrefix + size_t(jj) * (cells.x + 1);
                    s.coverage[j] += prefix[hi + 1] - prefix[lo];
                }
                for (int ii = lo; ii <= hi; ++ii) {
                    // A back face is one float32 step farther than its plane: it loses a tie
                    // with a front face at the same depth (a double-sided surface's two
                    // coincident patches), which otherwise went to the lower index and hid the
                    // surface's other side completely. hemicube.frag does the same.
                    // (For w > 0, the only depths that can win, nextafter(w, 0) is the float whose
                    // bits are one less: no library call per cell.)
                    float w = wa * cellA[ii] + wRow;
                    if (backFace && w > 0.0f) w = std::bit_cast<float>(std::bit_cast<uint32_t>(w) - 1u);
                    if (w > depthRow[ii]) {
                        depthRow[ii] = w;
                        itemRow[ii] = itemId;
                    }
                }
            }
        }
    }

    const glm::vec3 frame[3] = {x, y, z};
    gatherCells(eye, frame, row, s);
}

void HemicubeCpu::gatherCells(const glm::vec3& eye, const glm::vec3 frame[3], std::span<float> row, Scratch& s) const {
    std::fill(s.rowSum.begin(), s.rowSum.end(), 0.0);
    s.rays = 0;
    // The back of a one-sided surface absorbs: its cells hold no patch but are no sky either (the
    // sky's rays and the path tracer stop there too), so they count in the view of the surfaces.
    double backView = 0.0;
    if (!specular_) {
        double view = 0.0;
        for (uint32_t c = 0; c < faceOffset_[5]; ++c) {
            if (s.item[c] != kNoPatch) s.rowSum[s.item[c]] += deltaFormFactors_[c];
            else if (s.depth[c] > 0.0f) backView += deltaFormFactors_[c];
        }
        for (size_t j = 0; j < row.size(); ++j) {
            row[j] = float(s.rowSum[j]);
            view += s.rowSum[j];
        }
        s.surfaceView = view + backView;
        s.specularSky = 0.0;
        return;
    }
    // Extended form factors: a cell that sees a specular patch is continued from the eye along the
    // cell centre's direction (the same point sampling of the hemisphere as the cell itself), and
    // its delta form factor is passed on by k_r and k_t to the diffuse patches its ray reaches.
    // A block of B x B cells that all show the same specular item takes one ray through the
    // block's centre carrying the block's summed delta form factors (SpecularPathOptions::
    // blockCells): the world seen in a mirror is sampled at N / B, the rest at N, and the power is
    // the same; B = 2 makes the rays 4 x fewer (docs/extended_form_factors.md measures it).
    std::fill(s.extended.begin(), s.extended.end(), glm::dvec3(0.0));
    double specularView = 0.0;  // what the cells of pure specular patches pass on to a surface
    s.specularSky = 0.0;        // what they pass on to the sky
    const uint32_t n = settings_.resolution;
    const uint32_t block = std::max(1u, specular_->options().blockCells);
    for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
        const sh::uvec2 cells = sh::hemicubeFaceCells(face, n);
        const glm::vec3 right = sh::hemicubeFaceRight(face), up = sh::hemicubeFaceUp(face),
                        forward = sh::hemicubeFaceForward(face);
        const uint32_t base = faceOffset_[face];
        // One continued sample: `item` seen over face coordinates (a, b) with delta form factor dff.
        auto shade = [&](uint32_t item, double dff, float a, float b) {
            const glm::vec3 local = a * right + b * up + forward;
            const glm::vec3 dir = local.x * frame[0] + local.y * frame[1] + local.z * frame[2];
            if (item & kBackOfGlass) {  // through a transmitting surface from behind
                const double escaped = specular_->followCell(eye, dir, dff, s.extended, s.rays);
                specularView += dff - escaped;
                s.specularSky += escaped;
                return;
            }
            // A patch with radiosity of its own (a diffuse or emitting part) keeps its cells (once:
            // the walk passes on only what it reflects and transmits); a pure mirror's cells are a
            // surface but for the share that left the scene. Either way that share is the sky seen
            // in the mirror: a surface that keeps its cells hides the sky behind it, not the sky it
            // reflects (the sky's rays, computeSkyLight, count it so too).
            const bool keeps = specular_->keepsOwnCells(item);
            const double escaped = specular_->followCell(eye, dir, dff, s.extended, s.rays, nullptr, keeps);
            s.specularSky += escaped;
            if (keeps) {
                s.rowSum[item] += dff;
                specularView -= escaped;
            } else {
                specularView += dff - escaped;
            }
        };
        auto continued = [&](uint32_t item) {
            return item != kNoPatch && ((item & kBackOfGlass) || specular_->specular(item));
        };
        for (uint32_t j0 = 0; j0 < cells.y; j0 += block)
            for (uint32_t i0 = 0; i0 < cells.x; i0 += block) {
                const uint32_t j1 = std::min(cells.y, j0 + block), i1 = std::min(cells.x, i0 + block);
                const uint32_t first = s.item[base + j0 * cells.x + i0];
                bool uniform = block > 1 && continued(first);
                for (uint32_t j = j0; j < j1 && uniform; ++j)
                    for (uint32_t i = i0; i < i1 && uniform; ++i) uniform = s.item[base + j * cells.x + i] == first;
                if (uniform) {
                    double dff = 0.0;
                    float a = 0.0f, b = 0.0f;
                    for (uint32_t j = j0; j < j1; ++j)
                        for (uint32_t i = i0; i < i1; ++i) dff += deltaFormFactors_[base + j * cells.x + i];
                    for (uint32_t i = i0; i < i1; ++i) a += cellA_[face][i];
                    for (uint32_t j = j0; j < j1; ++j) b += cellB_[face][j];
                    shade(first, dff, a / float(i1 - i0), b / float(j1 - j0));
                    continue;
                }
                for (uint32_t j = j0; j < j1; ++j)
                    for (uint32_t i = i0; i < i1; ++i) {
                        const uint32_t c = base + j * cells.x + i;
                        const uint32_t item = s.item[c];
                        if (item == kNoPatch) {
                            if (s.depth[c] > 0.0f) backView += deltaFormFactors_[c];
                            continue;
                        }
                        if (!continued(item)) s.rowSum[item] += deltaFormFactors_[c];
                        else shade(item, deltaFormFactors_[c], cellA_[face][i], cellB_[face][j]);
                    }
            }
    }
    double seen = 0.0;
    for (size_t j = 0; j < row.size(); ++j) {
        row[j] = float(s.rowSum[j] + luminance(s.extended[j]));
        seen += s.rowSum[j];
    }
    s.surfaceView = seen + specularView + backView;
}

}  // namespace luz
