// Per-pixel direct light (`--direct pixel`), the sampling shared by the CPU ray pass
// (app/raytrace/light/pixel_direct) and the GPU one (shaders/whitted.comp), so both draw the very same
// points: the view-dependent pass of the multi-pass methods (Shirley 1990, "A ray tracing method
// for illumination calculation in diffuse-specular scenes"; Chen, Rushmeier, Miller & Turner 1991,
// "A progressive multi-pass method for global illumination") computes direct light at each
// visible point with shadow rays and takes only the indirect light from the radiosity solution.
//
// Random numbers are a hash of (pixel, shading point of that pixel's ray tree, sample, dimension)
// (the PCG hash of Jarzynski & Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3)): integer
// arithmetic, the same bits on both devices, independent of threads and runs.
//
// Area emitters: N samples per emitter (a glTF surface of one emissive material), stratified
// along the first coordinate of the unit square, which chooses a triangle by area (its CDF); both
// then place a uniform point in it (Shirley's square-to-triangle map, "Monte Carlo Techniques for Direct
// Lighting Calculations", 1996), combined by multiple importance sampling (Veach & Guibas 1995,
// the balance heuristic) with M = directBsdfSamples(N) cosine-distributed rays that find the
// emitters they hit. Area sampling alone has unbounded variance where a receiver meets an emitter
// (cos cos / r^2 as r -> 0: a furnace's corners read 6x their value at 16 samples); with the
// cosine rays every sample's share is at most pi L_e / M. Both strategies give a sample at y
// (a unit vector w from x, r away) the weight directEmitterTerm:
//     L_e cos(x) / (N p_area(w) + M p_cos(w)),  p_area = r^2 / (cos(y) A),  p_cos = cos(x) / pi,
// A the emitter's area: unbiased for H(x) = integral L_e cos cos / r^2 V dA.
// Sky: N cosine-distributed directions (Malley's method, stratified as above); each unoccluded one
// adds pi L / N.
#ifndef LUZ_SHARED_DIRECT_SAMPLING_H
#define LUZ_SHARED_DIRECT_SAMPLING_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

const float kDirectPi = 3.14159265358979323846f;

// One emitter (a surface of one emissive material): its triangles are entries [first, first + count).
struct EmitterRange {
    uint first;
    uint count;
    float area;      // m^2, the sum of its triangles' areas
    float radiance;  // its L_e's largest channel
    vec4 bounds;     // xyz: the centre of its triangles' bounding box; w: the radius about it that holds them
};

// ---- Many emitters (a CAD assembly whose parts glow, a building's ceiling lights): the area
// samples go where the light is. Each emitter's irradiance at x is bounded before any ray, L_e
// times its solid angle at most (A / d^2 from its bounding sphere, pi at most); an emitter gets the
// full N samples where its bound is at least 1 / kDirectFullShares of all emitters' bounds summed,
// proportionally fewer below, and at least 1 (Ward 1991, "Adaptive shadow testing for ray
// tracing": the dim lights' share is small, so their few samples add little variance). A scene of
// up to kDirectFullShares emitters that matter samples each N times, as before; the CAD furnace's
// 84 emitting parts took 1 380 shadow rays a shading point, now about 150. The count is a function
// of x and the emitter alone, so the cosine rays' multiple importance weights use the same N_e and
// the estimate stays unbiased.
const float kDirectFullShares = 4.0f;

LUZ_FN float directEmitterBound(vec3 x, EmitterRange e) {
    vec3 d = x - vec3(e.bounds.x, e.bounds.y, e.bounds.z);
    float dist = max(sqrt(dot(d, d)) - e.bounds.w, 0.0f);
    float solidAngle = dist * dist * kDirectPi > e.area ? e.area / (dist * dist) : kDirectPi;
    return e.radiance * solidAngle;
}

// The area samples of an emitter whose bound is `bound`, of `total` over all emitters: in [1, n].
LUZ_FN uint directEmitterSamples(uint n, float bound, float total) {
    if (!(total > 0.0f) || !(bound < total)) return n;
    float share = float(n) * kDirectFullShares * bound / total;
    return share >= float(n) ? n : max(1u, uint(ceil(share)));
}

// The cosine rays per shading point that share the emitters' integral with their N area samples
// each: a quarter as many (their closest-hit rays cost more than the shadow rays, and one already
// bounds the variance), at least one.
LUZ_FN uint directBsdfSamples(uint n) { return (n + 3u) / 4u; }

const uint kNoEmitter = 0xffffffffu;

// One emissive triangle: its index in the trace scene, the emitter's area CDF up to and including
// it (the last entry of an emitter holds exactly 1), and its emitted radiance L_e.
struct EmitterEntry {
    uint triangle;
    float cdf;
    float unused0;
    float unused1;
    vec4 radiance;  // rgb: L_e
};

LUZ_FN uint directHash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// 32 random bits for (pixel, shading point, sample, dimension).
LUZ_FN uint directBits(uint pixel, uint point, uint sampleIndex, uint dimension) {
    return directHash(pixel ^ directHash(point * 0x9e3779b9u ^ directHash(sampleIndex * 4u + dimension)));
}

// A number in [0, 1) for (pixel, shading point, sample, dimension): 24 bits, exact in float.
LUZ_FN float directRandom(uint pixel, uint point, uint sampleIndex, uint dimension) {
    return float(directBits(pixel, point, sampleIndex, dimension) >> 8u) * (1.0f / 16777216.0f);
}

// Sample k of n in the unit square, stratified (jittered grid when n is a square, else 1D strata).
LUZ_FN vec2 directStratum(uint k, uint n, float r0, float r1) {
    uint side = uint(sqrt(float(n)) + 0.5f);
    if (side * side == n) return vec2((float(k % side) + r0) / float(side), (float(k / side) + r1) / float(side));
    return vec2((float(k) + r0) / float(n), r1);
}

// Sample k of n on an emitter: n strata along the first coordinate, which walks the emitter's
// triangles by their area CDF, so each stratum is an n-th of the emitter's area, in the order its
// triangles come (the patch mesh's, piece by piece over the surface); the second is free. A 2D grid
// here would stratify within one triangle only, and an emitter is meshed into many.
LUZ_FN vec2 directEmitterStratum(uint k, uint n, float r0, float r1) { return vec2((float(k) + r0) / float(n), r1); }

// ---- --spp N: one stratified set per pixel, shared out over its subpixel samples.
// The N subpixel samples of a pixel (its `slots`) draw from one stratified set of n x N points per
// emitter (and per set of cosine or sky rays), n per sample, instead of N independent sets of n:
// where the samples see about the same point (all but edge pixels) their average is then an
// n N-point stratified estimate, not the mean of N n-point ones (docs/antialiasing.md measured the
// latter losing the emitter's stratification). This is interleaved sampling (Keller & Heidrich
// 2001, "Interleaved Sampling"): one well-distributed set partitioned among neighbouring samples.
// The partition: the n N strata form n coarse strata of N fine ones each; the sample in `slot`
// takes fine stratum (slot + rotation) mod N of every coarse stratum, so each sample's subset is
// itself stratified (one point per coarse stratum, like a set of n) and the union over the slots is
// every fine stratum exactly once. `rotation` is the pixel's own random number in [0, N) (a
// Cranley-Patterson rotation of the slots, 1976): it makes the fine offset a sample takes uniform,
// so each sample's own estimate is unbiased too, which matters at edge pixels, where the samples
// see different surfaces and no average over slots happens. With N = 1 every function below is
// the single-sample one above, bit for bit (the same strata, numbers and order).

// The pixel's rotation of the slots for the set that starts at sampleIndex (dimension 2, which
// no point of any set draws): uniform in [0, slots).
LUZ_FN uint directSlotRotation(uint pixel, uint point, uint sampleIndex, uint slots) {
    return slots > 1u ? directBits(pixel, point, sampleIndex, 2u) % slots : 0u;
}

// The fine stratum (of n x slots) that point j (of n) of the sample in `slot` takes: one in each of
// the n coarse strata, all at the same rotated offset.
LUZ_FN uint directSharedIndex(uint j, uint slot, uint slots, uint rotation) {
    return j * slots + (slot + rotation) % slots;
}

// Fine stratum f of n x slots in the unit square (the cosine and sky rays). When n and slots are
// both squares (a^2, b^2; --spp 4 with 4 or 16 rays a sample) the strata nest: a jittered grid of
// side a b whose coarse a x a cells hold b x b fine ones each, f = coarse x slots + fine, so each
// sample's n points form a jittered a x a grid on their own. Otherwise directStratum's layout of
// all n x slots (a grid when that is a square, else strata along the first coordinate).
LUZ_FN vec2 directSharedStratum(uint f, uint n, uint slots, float r0, float r1) {
    uint a = uint(sqrt(float(n)) + 0.5f);
    uint b = uint(sqrt(float(slots)) + 0.5f);
    if (slots > 1u && a * a == n && b * b == slots) {
        uint coarse = f / slots, fine = f % slots;
        float side = float(a * b);
        return vec2((float((coarse % a) * b + fine % b) + r0) / side, (float((coarse / a) * b + fine / b) + r1) / side);
    }
    return directStratum(f, n * slots, r0, r1);
}

// A uniform point of triangle (p0, p1, p2) from (a, b) in the unit square (area preserving).
LUZ_FN vec3 directTrianglePoint(vec3 p0, vec3 p1, vec3 p2, float a, float b) {
    float s = sqrt(a);
    return (1.0f - s) * p0 + (s * (1.0f - b)) * p1 + (s * b) * p2;
}

// The irradiance one sample at y (either strategy) brings to point x (unit normal n) before
// visibility: L_e cos(x) / (N r^2 / (cos(y) A) + M cos(x) / pi) (the balance heuristic's combined
// estimator); 0 where either side faces away (then no ray is cast). ny: the emitter triangle's
// unit front normal (it emits from its front only); area: the emitter's; n, m: samples per strategy.
LUZ_FN vec3 directEmitterTerm(vec3 x, vec3 n, vec3 y, vec3 ny, vec3 radiance, float area, uint nArea, uint mCosine) {
    vec3 d = y - x;
    float r2 = dot(d, d);
    if (!(r2 > 0.0f)) return vec3(0.0f);
    float r = sqrt(r2);
    float cosX = dot(n, d) / r;
    float cosY = -dot(ny, d) / r;
    if (!(cosX > 0.0f) || !(cosY > 0.0f) || !(area > 0.0f)) return vec3(0.0f);
    float pdfs = float(nArea) * r2 / (cosY * area) + float(mCosine) * cosX / kDirectPi;
    return radiance * (cosX / pdfs);
}

// A cosine-distributed direction about unit normal n from (a, b) in the unit square (Malley: a
// uniform point on the disc by the polar map, lifted to the hemisphere).
LUZ_FN vec3 directCosineDirection(vec3 n, float a, float b) {
    vec3 t = abs(n.x) > 0.5f ? vec3(-n.y, n.x, 0.0f) : vec3(0.0f, -n.z, n.y);
    t = normalize(t);
    vec3 bt = cross(n, t);
    float r = sqrt(a);
    float phi = 2.0f * kDirectPi * b;
    float z = sqrt(max(0.0f, 1.0f - a));
    return normalize((r * cos(phi)) * t + (r * sin(phi)) * bt + z * n);
}

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::EmitterRange) == 32);
static_assert(sizeof(luz::shared::EmitterEntry) == 32);
#endif

#endif
