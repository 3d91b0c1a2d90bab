#version 450
// Hemicube setup: for one polygon (a patch, or one of a grouped patch's) and hemicube, on each face that sees it, its padded screen box and the CPU's edge, side and depth tests, computed as the CPU computes them.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"

layout(local_size_x = kHemicubeSetupGroupSize) in;
layout(set = 0, binding = kHemicubePatchesBinding, std430) readonly buffer Patches { HemicubePatch patches[]; };
layout(set = 0, binding = kHemicubeFramesBinding, std430) readonly buffer Frames { HemicubeFrame frames[]; };
layout(set = 0, binding = kHemicubeSetupsBinding, std430) writeonly buffer Setups { HemicubeSetup setups[]; };
layout(set = 0, binding = kHemicubeSeenBinding, std430) writeonly buffer Seen { uint seen[]; };
layout(push_constant) uniform Push { HemicubeSetupPush pc; };
#ifdef LUZ_WORK_LISTS
#extension GL_KHR_shader_subgroup_ballot : require
// The compute rasterizer's work lists (hemicube_visibility.comp) instead of seen flags: order does
// not matter there, the visibility keys carry the drawing order.
layout(set = 0, binding = kHemicubeSmallWorkBinding, std430) writeonly buffer SmallWork { uint smallWork[]; };
layout(set = 0, binding = kHemicubeLargeWorkBinding, std430) writeonly buffer LargeWork { uint largeWork[]; };
layout(set = 0, binding = kHemicubeRasterArgsBinding, std430) buffer RasterArgs { uint rasterArgs[]; };

// Appends the kept (hemicube, face, polygon)s of the subgroup's lanes to their lists (small or
// large box), one atomic per list and subgroup (one per lane measured 2.5x slower set-up on
// lavapipe), and grows each list's dispatch to the groups it now needs (capped; they stride).
// Called in uniform control flow by every lane still running.
void appendWork(bool kept, uint slot, uint cells) {
    for (uint list = 0u; list < 2u; ++list) {
        const bool mine = kept && (list == 0u) == (cells <= kHemicubeSmallBoxCells);
        const uvec4 ballot = subgroupBallot(mine);
        const uint total = subgroupBallotBitCount(ballot);
        if (total == 0u) continue;
        const uint args = list == 0u ? kHemicubeSmallArgs : kHemicubeLargeArgs;
        uint base = 0u;
        if (subgroupElect()) {
            base = atomicAdd(rasterArgs[args + 3u], total);
            const uint groups = (base + total + kHemicubeVisibilityGroupSize - 1u) / kHemicubeVisibilityGroupSize;
            atomicMax(rasterArgs[args], min(groups, kHemicubeMaxRasterGroups));
        }
        base = subgroupBroadcastFirst(base);
        if (!mine) continue;
        const uint k = base + subgroupBallotExclusiveBitCount(ballot);
        if (list == 0u) smallWork[k] = slot;
        else largeWork[k] = slot;
    }
}
#endif

// Evaluated left to right without contraction, as glm (and so the CPU reference) does.
float dot3(vec3 a, vec3 b) {
    precise float r = a.x * b.x + a.y * b.y + a.z * b.z;
    return r;
}

const float kGuard = 2.0;  // the CPU's guard band: polygons are clipped to |right|, |up| <= 2 forward

// One edge of the patch through the CPU's Sutherland-Hodgman clips against dot(coeff, v) + w > 0.
// In a convex polygon each original edge keeps one segment, and the CPU computes a crossing on it
// from that segment's own ends (from the inside end towards the outside end), so tracking the
// segment alone reproduces the CPU's clipped corners bit for bit. (The edges the clips add lie on
// the guard band, outside the face, or on the near plane, which only a patch within ~1e-9 of the
// scene diagonal of the eye brings into the face; neither is kept. When no original edge
// survives, see setupFace.)
void clipSegment(inout vec3 p, inout vec3 q, inout bool alive, vec3 coeff, float w) {
    precise float dp = dot3(coeff, p) + w;
    precise float dq = dot3(coeff, q) + w;
    const bool inP = dp > 0.0, inQ = dq > 0.0;
    if (!inP && !inQ) alive = false;
    if (!alive || inP == inQ) return;
    if (inP) {
        precise float t = dp / (dp - dq);
        precise vec3 r = p + t * (q - p);
        q = r;
    } else {
        precise float t = dq / (dq - dp);
        precise vec3 r = q + t * (p - q);
        p = r;
    }
}

// Whether face `face` sees the patch (corners f[] and normal in the hemicube frame, planeD its
// plane's offset from the eye, orient the sign of its projected area) at any cell centre; if so,
// writes setups[slot] with the CPU's tests for the fragment stage. Follows
// HemicubeCpu::computeRow step by step.
bool setupFace(uint slot, uint face, const vec3 f[4], uint count, vec3 normalFrame, float planeD, float orient,
               uint item, out uint cellCount) {
    cellCount = 0u;
    const float near = pc.near;
    const vec3 right = hemicubeFaceRight(face), up = hemicubeFaceUp(face), forward = hemicubeFaceForward(face);
    const float lowerB = face == kHemicubeTopFace ? -1.0 : 0.0;

    // Face space (right, up, forward): the face's signed permutation of the frame coordinates
    // (exact); the cheap frustum cull; whether near or guard-band clipping is needed.
    vec3 c[4];
    bool allBehind = true, allRight = true, allLeft = true, allAbove = true, allBelow = true;
    bool needNear = false, needGuard = false;
    for (uint k = 0u; k < 4u; ++k) {
        c[k] = vec3(dot3(f[k], right), dot3(f[k], up), dot3(f[k], forward));
        if (k >= count) continue;
        allBehind = allBehind && c[k].z <= near;
        allRight = allRight && c[k].x >= c[k].z;
        allLeft = allLeft && c[k].x <= -c[k].z;
        allAbove = allAbove && c[k].y >= c[k].z;
        allBelow = allBelow && c[k].y <= lowerB * c[k].z;
        needNear = needNear || c[k].z <= near;
        needGuard = needGuard || abs(c[k].x) >= kGuard * c[k].z || abs(c[k].y) >= kGuard * c[k].z;
    }
    if (allBehind || allRight || allLeft || allAbove || allBelow) return false;

    // Each edge: clipped as the CPU clips, projected, then the CPU's edge function from its
    // lexicographically smaller end. Zero-length edges are the repeated points the CPU drops.
    // Edges under which every point of the face passes cannot change a cell and are not kept;
    // one under which none passes hides the patch.
    uint edges = 0u, inclusiveBits = 0u;
    bool anyAlive = false;
    vec2 lo = vec2(3.0), hi = vec2(-3.0);  // of the clipped edges' ends
    vec3 kept[4] = vec3[4](vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    bool isKept[4] = bool[4](false, false, false, false);
    for (uint k = 0u; k < 4u; ++k) {
        if (k >= count) continue;
        vec3 p = c[k], q = c[k + 1u == count ? 0u : k + 1u];
        bool alive = true;
        if (needNear) clipSegment(p, q, alive, vec3(0.0, 0.0, 1.0), -near);
        if (needGuard) {
            clipSegment(p, q, alive, vec3(-1.0, 0.0, kGuard), 0.0);
            clipSegment(p, q, alive, vec3(1.0, 0.0, kGuard), 0.0);
            clipSegment(p, q, alive, vec3(0.0, -1.0, kGuard), 0.0);
            clipSegment(p, q, alive, vec3(0.0, 1.0, kGuard), 0.0);
        }
        if (!alive) continue;
        anyAlive = true;
        vec2 p0 = vec2(p.x / p.z, p.y / p.z), p1 = vec2(q.x / q.z, q.y / q.z);
        lo = min(lo, min(p0, p1));
        hi = max(hi, max(p0, p1));
        if (p0 == p1) continue;
        float sign = orient;
        if (p1.x < p0.x || (p1.x == p0.x && p1.y < p0.y)) {
            const vec2 t = p0;
            p0 = p1;
            p1 = t;
            sign = -sign;
        }
        precise float ea = p0.y - p1.y, eb = p1.x - p0.x;
        precise float ec = -(ea * p0.x + eb * p0.y);
        const vec3 e = vec3(sign * ea, sign * eb, sign * ec);
        // e is affine: its extremes over the face rectangle are at the corners; the margin covers
        // the rounding of evaluating it at a cell centre.
        const float margin = 1e-5 * (abs(e.x) + abs(e.y) + abs(e.z));
        const vec4 corners = vec4(-e.x + lowerB * e.y, e.x + lowerB * e.y, -e.x + e.y, e.x + e.y) + vec4(e.z);
        const float lowest = min(min(corners.x, corners.y), min(corners.z, corners.w));
        const float highest = max(max(corners.x, corners.y), max(corners.z, corners.w));
        if (lowest > margin) continue;        // passes everywhere on the face
        if (highest < -margin) return false;  // passes nowhere
        setups[slot].edge[edges] = vec4(e, 0.0);
        if (sign > 0.0) inclusiveBits |= 1u << (8u + edges);
        ++edges;
        kept[k] = e;
        isKept[k] = true;
    }
    if (!anyAlive) {
        // No edge reaches the clipped region (the guard band's pyramid beyond the near plane), so
        // the CPU's clipped polygon is either empty or that whole region (its edges then all lie
        // on the guard band: every cell passes). Which one: is the face's central ray inside the
        // cone from the eye over the patch? (Well conditioned: no edge plane passes near it.)
        for (uint k = 0u; k < 4u; ++k) {
            if (k >= count) continue;
            const vec3 a = c[k], b = c[k + 1u == count ? 0u : k + 1u];
            if (!(orient * (a.x * b.y - a.y * b.x) > 0.0)) return false;
        }
    }

    // A box around the cells that can pass, within the face: without clipping, the corners' box;
    // with it, the clipped polygon has corners on the guard band or near plane too, so instead
    // the face rectangle is shrunk against each kept edge's half-plane (a superset either way).
    vec2 boxLo = vec2(-1.0, lowerB), boxHi = vec2(1.0);
    if (!needNear && !needGuard && anyAlive) {
        boxLo = max(boxLo, lo);
        boxHi = min(boxHi, hi);
    }
    for (int pass = 0; pass < 2; ++pass) {
        for (uint k = 0u; k < 4u; ++k) {
            if (!isKept[k]) continue;
            const vec3 e = kept[k];  // e.x a + e.y b + e.z >= 0 inside
            // b >= (e.y > 0) or <= (e.y < 0) (-e.z - e.x a) / e.y for an a of the box: the
            // loosest such bound is at the a where e.x a is largest. Likewise for a.
            if (e.y != 0.0) {
                const float bound = (-e.z - max(e.x * boxLo.x, e.x * boxHi.x)) / e.y;
                if (e.y > 0.0) boxLo.y = max(boxLo.y, bound);
                else boxHi.y = min(boxHi.y, bound);
            }
            if (e.x != 0.0) {
                const float bound = (-e.z - max(e.y * boxLo.y, e.y * boxHi.y)) / e.x;
                if (e.x > 0.0) boxLo.x = max(boxLo.x, bound);
                else boxHi.x = min(boxHi.x, bound);
            }
        }
    }
    // Padded by 1/16 of a cell (the rasterizer snaps corners by at most 1/512 cell at 8 sub-pixel
    // bits; the rounding above is ~1e-6 of the face) and kept within the face: cell centres are
    // strictly inside it, so nothing is lost and no quad reaches into another face.
    const float pad = pc.cell * (1.0 / 16.0);
    boxLo = max(boxLo - vec2(pad), vec2(-1.0, lowerB));
    boxHi = min(boxHi + vec2(pad), vec2(1.0));
    if (!(boxLo.x < boxHi.x && boxLo.y < boxHi.y)) return false;
    setups[slot].box = vec4(boxLo, boxHi);
#ifdef LUZ_WORK_LISTS
    // The cells whose centres -1 + (i + 0.5) cell (a) and lowerB + (j + 0.5) cell (b) lie in the
    // box (the pad is far above the rounding of these divisions).
    const uvec2 faceCells = hemicubeFaceCells(face, pc.resolution);
    const ivec2 first = max(ivec2(ceil((boxLo - vec2(-1.0, lowerB)) / pc.cell - 0.5)), ivec2(0));
    const ivec2 last = min(ivec2(floor((boxHi - vec2(-1.0, lowerB)) / pc.cell - 0.5)), ivec2(faceCells) - 1);
    if (first.x > last.x || first.y > last.y) return false;
    cellCount = uint(last.x - first.x + 1) * uint(last.y - first.y + 1);
    setups[slot].info.zw = uvec2(uint(first.x) | (uint(last.x) << 16u), uint(first.y) | (uint(last.y) << 16u));
#endif

    // The CPU's inverse depth along ray (a, b, 1): w = wa a + (wb b + wc).
    const vec3 nFace = vec3(dot3(normalFrame, right), dot3(normalFrame, up), dot3(normalFrame, forward));
    setups[slot].depth = vec4(nFace.x / planeD, nFace.y / planeD, nFace.z / planeD, 0.0);
    setups[slot].info.xy = uvec2(item, edges | inclusiveBits);
    return true;
}

void main() {
    const uint patchIndex = gl_GlobalInvocationID.x;
    const uint h = gl_GlobalInvocationID.y;
    if (patchIndex >= pc.polygonCount || h >= pc.hemicubes) return;
    uint slot = h * kHemicubeFaces * pc.polygonCount + patchIndex;  // face 0; + polygonCount per face
#ifndef LUZ_WORK_LISTS
    for (uint face = 0u; face < kHemicubeFaces; ++face) seen[slot + face * pc.polygonCount] = 0u;
#endif
    if (frames[h].info.y != 0u) return;  // a shooter whose row is cached: nothing to draw

    const vec3 eye = frames[h].eye.xyz;
    const vec3 axisX = frames[h].axisX.xyz, axisY = frames[h].axisY.xyz, axisZ = frames[h].axisZ.xyz;
    const vec3 normal = patches[patchIndex].normal.xyz;
    // The CPU's side test: the eye behind patch j's plane makes it a back face (occludes,
    // receives nothing); a plane through the eye, within rounding (or NaN), has no solid angle.
    precise vec3 toCentre = patches[patchIndex].centre.xyz - eye;
    const float planeD = dot3(normal, toCentre);
    const uint owner = patches[patchIndex].info.y;  // the polygon's patch: never its own hemicube's
    // Not the sender's own: items [info.x, info.x + max(info.z, 1)) (a patch, or with patches and
    // elements the patch's elements; unsigned, so owner < info.x wraps and is drawn).
    if (owner - frames[h].info.x < max(frames[h].info.z, 1u) || !(abs(planeD) > pc.planeEpsilon)) return;
    const uint count = min(patches[patchIndex].info.x, 4u);

    // Corners in the hemicube frame, as the CPU computes them; the CPU's cull of patches under
    // the sender's tangent plane.
    vec3 f[4];
    float maxZ = -3.4e38;
    for (uint k = 0u; k < 4u; ++k) {
        precise vec3 p = patches[patchIndex].corner[k].xyz - eye;
        f[k] = vec3(dot3(p, axisX), dot3(p, axisY), dot3(p, axisZ));
        if (k < count) maxZ = max(maxZ, f[k].z);
    }
    if (maxZ <= 0.0) return;
    const vec3 normalFrame = vec3(dot3(normal, axisX), dot3(normal, axisY), dot3(normal, axisZ));
    const uint item = planeD > 0.0 ? kHemicubeBackFace : owner;

    // Sign of the projected polygon's area (the CPU sums it, in double, over the clipped corners):
    // for corners in front of the eye it is the sign of det(c0, c1, c2) = N . (c0 - eye), N the
    // winding normal, i.e. sign(planeD) times the sign of N . normal. Computed that way it is
    // robust even for a plane passing within rounding of the eye, where det itself is not. The
    // frames and faces are rotations, so the sign is the same on every face.
    const vec3 v0 = patches[patchIndex].corner[0].xyz;
    vec3 winding = cross(patches[patchIndex].corner[1].xyz - v0, patches[patchIndex].corner[2].xyz - v0);
    if (count == 4u) winding += cross(patches[patchIndex].corner[2].xyz - v0, patches[patchIndex].corner[3].xyz - v0);
    const float facing = dot(winding, normal);
    if (!(facing != 0.0)) return;  // degenerate patch: no area
    const float orient = (facing > 0.0) == (planeD > 0.0) ? 1.0 : -1.0;

    for (uint face = 0u; face < kHemicubeFaces; ++face) {
        uint cells;
        const bool kept = setupFace(slot, face, f, count, normalFrame, planeD, orient, item, cells);
#ifdef LUZ_WORK_LISTS
        appendWork(kept, slot, cells);
#else
        if (kept) seen[slot] = 1u;
#endif
        slot += pc.polygonCount;
    }
}
