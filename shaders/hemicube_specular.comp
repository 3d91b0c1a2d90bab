#version 450
// Extended form factors on the device (Wallace, Cohen & Greenberg 1987; Sillion & Puech 1989): the
// hemicube cells that see a mirror or glass are continued as rays from the eye through the path
// soup's BVH, and each branch's k_r / k_t product times the cells' delta form factor lands on the
// diffuse patch it ends on. The device twin of HemicubeCpu::gatherCells's continued cells and of
// SpecularPaths::walk (radiosity/form_factors/specular_paths.cpp), rule for rule: the same blocks
// of cells, directions, BVH walk, shading normals, split and cuts. A branch lands with its k
// product per channel: the rows get its Rec. 709 luminance (HemicubeCpu's one-channel rows) and,
// where mirrors or glass tint (pc.channels 3), each channel's deposit goes to its own block.
//
// Runs between the compute rasterizer and the reduction: a continued cell of a pure specular patch
// (no radiosity of its own) or of the back of glass is cleared from the visibility buffer, so the
// reduction adds it to no patch and to no back-face view, as the CPU's gatherCells counts it.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"
#include "shared/hemicube_specular_gpu.h"
#include "shared/bvh_trace.h"

layout(local_size_x = kSpecularGroupSize) in;
layout(std430, binding = kSpecularVisibilityBinding) buffer Visibility { uint visibility[]; };
layout(std430, binding = kSpecularPolygonsBinding) readonly buffer Polygons { HemicubePatch polygons[]; };
layout(std430, binding = kSpecularFramesBinding) readonly buffer Frames { HemicubeFrame frames[]; };
layout(std430, binding = kSpecularDeltaBinding) readonly buffer Delta { uint delta[]; };
layout(std430, binding = kSpecularRowsBinding) buffer Rows { uint rows[]; };
layout(std430, binding = kSpecularCornersBinding) readonly buffer Corners { vec4 corners[]; };
layout(std430, binding = kSpecularTrianglesBinding) readonly buffer Triangles { uvec2 triangles[]; };
layout(std430, binding = kSpecularNodesBinding) readonly buffer Nodes { Box nodes[]; };
layout(std430, binding = kSpecularIndicesBinding) readonly buffer Indices { uint indices[]; };
layout(std430, binding = kSpecularPatchesBinding) readonly buffer Patches { SpecularPatchGpu patches[]; };
layout(std430, binding = kSpecularShadingBinding) readonly buffer Shading { uint triangleShading[]; };
layout(std430, binding = kSpecularNormalsBinding) readonly buffer Normals { vec4 shadingNormals[]; };
layout(std430, binding = kSpecularRaysBinding) buffer Rays { uint rayCount[]; };
layout(std430, binding = kSpecularThroughBinding) buffer Through { uint through[]; };
layout(std430, binding = kSpecularChannelsBinding) buffer Channels { uint channelThrough[]; };
layout(push_constant) uniform Push { HemicubeSpecularPush pc; };
// --max-depth + 2 (shared/hemicube_specular_gpu.h): the stack the pipeline's depth needs.
layout(constant_id = kSpecularSpecStack) const uint kStackSize = kSpecularDefaultStack;

const float kInfinity = 1e39;  // rounds to +inf, the CPU's kRayInfinity
// A cell's item as the CPU's z-buffer holds it: a patch, a transmitting patch seen from behind
// (kBackOfGlass | patch), or none (nothing, or the back of an opaque surface).
const uint kBackOfGlass = 0x80000000u;
const uint kNone = 0xffffffffu;

vec3 corner(uint triangle, uint k) { return corners[3u * triangle + k].xyz; }
bool frontOnly(uint triangle) { return (triangles[triangle].y & kSpecularFrontOnly) != 0u; }
void bvhCountBox() {}
void bvhCountTriangle() {}
LUZ_BVH_CLOSEST_HIT(soupClosestHit, nodes, indices)

float maxChannel(vec3 c) { return max(c.r, max(c.g, c.b)); }
// Rec. 709, as specular_paths.h's luminance (a grey weight w gives w).
float luminance(vec3 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
uint fixedShare(uint dff, float weight) { return uint(float(dff) * weight + 0.5); }

uint cellIndex(uint h, uint r, uint i) { return (h * 3u * pc.resolution + r) * pc.resolution + i; }

uint cellItem(uint cell) {
    uint low = visibility[2u * cell];
    if (low == kHemicubeKeyNone) return kNone;
    uint owner = polygons[low >> 1u].info.y;
    if ((low & 1u) == 0u) return owner;
    return patches[owner].metal.a > 0.0 ? (owner | kBackOfGlass) : kNone;
}

bool continued(uint item) {
    return item != kNone && ((item & kBackOfGlass) != 0u || patches[item].info.x != 0u);
}

bool keepsOwn(uint item) { return (item & kBackOfGlass) == 0u && patches[item].info.y != 0u; }

// The reduction must not count a continued cell that keeps nothing of its own (a pure mirror's,
// the back of glass): both words to "nothing".
void consume(uint cell, uint item) {
    if (keepsOwn(item)) return;
    visibility[2u * cell] = kHemicubeKeyNone;
    visibility[2u * cell + 1u] = kHemicubeKeyNone;
}

struct Branch {
    vec3 origin;
    vec3 dir;
    vec3 weight;  // the product of the k's met, per channel
    uint depth;
};

// What this invocation's cells did beyond the rows (shared/hemicube_gpu.h, kHemicubeRowTail).
uint continuedDff = 0u, escapedDff = 0u, depositedDff = 0u;

// SpecularPaths::walk from the eye along dir, adding dff times each landing branch's weight to the
// row of hemicube h (and to depositedDff); returns the rays cast, and in `escaped` the part of dff
// that left the scene.
// cellCounted: the cell's patch keeps its cells (the reduction counts the cell for it), so the
// first landing, on that patch, adds nothing (SpecularPaths::followCell).
uint follow(uint h, vec3 eye, vec3 dir, uint dff, bool cellCounted, out uint escaped) {
    escaped = 0u;
    Branch stack[kStackSize];
    uint top = 0u;
    stack[top++] = Branch(eye, dir, vec3(1.0), 0u);
    uint rays = 0u;
    uint rowBase = h * pc.patchCount;
    while (top > 0u) {
        Branch b = stack[--top];
        ++rays;
        if (pc.nodeCount == 0u) continue;
        Hit hit = soupClosestHit(prepareRay(b.origin, b.dir, 0.0, kInfinity));
        if (hit.triangle == kBvhNoTriangle) {  // out of the scene: the sky's share
            escaped += fixedShare(dff, luminance(b.weight));
            continue;
        }
        uint tri = hit.triangle;
        vec3 p0 = corner(tri, 0u), p1 = corner(tri, 1u), p2 = corner(tri, 2u);
        vec3 ng = cross(p1 - p0, p2 - p0);
        float ngLength = length(ng);
        if (!(ngLength > 0.0) || !rayFinite(ngLength)) continue;
        vec3 normal = ng / ngLength;
        vec3 v = normalize(b.dir);
        bool front = dot(v, normal) < 0.0;
        uint owner = triangles[tri].x;
        SpecularPatchGpu m = patches[owner];
        bool dielectric = m.metal.a > 0.0;
        if (!front && !dielectric) continue;  // the back of an opaque surface absorbs
        if (front && m.info.y != 0u && !(cellCounted && b.depth == 0u)) {
            uint share = fixedShare(dff, luminance(b.weight));
            if (share != 0u) {
                atomicAdd(rows[rowBase + owner], share);
                atomicAdd(through[rowBase + owner], share);  // the shots' reciprocal part
                depositedDff += share;
            }
            if (pc.channels == 3u)
                for (uint c = 0u; c < 3u; ++c) {
                    uint part = fixedShare(dff, b.weight[c]);
                    if (part != 0u) atomicAdd(channelThrough[(c * pc.hemicubes + h) * pc.patchCount + owner], part);
                }
        }
        if (m.info.x == 0u || b.depth >= pc.maxDepth) continue;

        vec3 facing = front ? normal : -normal;
        vec3 point = (1.0 - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
        float ior = m.tint.a;
        float etaI = front ? 1.0 : ior, etaT = front ? ior : 1.0;
        float eta = etaI / etaT;
        vec3 shading = vec3(0.0);
        uint firstNormal = triangleShading[tri];
        if (firstNormal != kSpecularFlat)
            shading = rayInterpolatedNormal(shadingNormals[firstNormal].xyz, shadingNormals[firstNormal + 1u].xyz,
                                            shadingNormals[firstNormal + 2u].xyz, hit.u, hit.v);
        vec3 n = raySpecularNormal(v, facing, front ? shading : -shading, dielectric ? eta : 0.0);
        RaySpecularSplit split = raySpecularSplit(v, n, etaI, etaT, m.metal.rgb, m.metal.a, m.tint.rgb);
        vec3 wt = b.weight * split.kt, wr = b.weight * split.kr;
        // Transmission pushed first, so reflection is walked first, as on the CPU.
        if (maxChannel(wt) > 0.0 && maxChannel(wt) >= pc.minWeight && top < kStackSize)
            stack[top++] = Branch(rayOffsetOrigin(point, -facing, pc.offsetScale), split.transmitted, wt, b.depth + 1u);
        if (maxChannel(wr) > 0.0 && maxChannel(wr) >= pc.minWeight && top < kStackSize)
            stack[top++] = Branch(rayOffsetOrigin(point, facing, pc.offsetScale), rayMirrorDirection(v, n), wr,
                                  b.depth + 1u);
    }
    return rays;
}

void main() {
    uint h = gl_GlobalInvocationID.y;
    if (h >= pc.hemicubes) return;
    uint n = pc.resolution, block = pc.block;
    uint across = (n + block - 1u) / block;
    uint topBlocks = across * across, sideRows = (n / 2u + block - 1u) / block;
    uint k = gl_GlobalInvocationID.x;
    if (k >= topBlocks + 4u * across * sideRows) return;
    uint face = 0u, local = k;
    if (k >= topBlocks) {
        face = 1u + (k - topBlocks) / (across * sideRows);
        local = (k - topBlocks) % (across * sideRows);
    }
    uvec2 cells = hemicubeFaceCells(face, n);
    uint i0 = (local % across) * block, j0 = (local / across) * block;
    uint i1 = min(cells.x, i0 + block), j1 = min(cells.y, j0 + block);
    uint faceRow = face == kHemicubeTopFace ? 0u : n + (face - 1u) * (n / 2u);  // the tile row of face row 0

    HemicubeFrame frame = frames[h];
    vec3 eye = frame.eye.xyz;
    vec3 right = hemicubeFaceRight(face), up = hemicubeFaceUp(face), forward = hemicubeFaceForward(face);
    uint rays = 0u;
    uint first = cellItem(cellIndex(h, faceRow + j0, i0));
    bool same = block > 1u && continued(first);
    for (uint j = j0; j < j1 && same; ++j)
        for (uint i = i0; i < i1 && same; ++i) same = cellItem(cellIndex(h, faceRow + j, i)) == first;
    if (same) {
        // One ray through the block's centre with the block's summed delta form factors.
        uint dff = 0u;
        float a = 0.0, b = 0.0;
        for (uint j = j0; j < j1; ++j)
            for (uint i = i0; i < i1; ++i) dff += delta[(faceRow + j) * n + i];
        for (uint i = i0; i < i1; ++i) a += hemicubeCellCentre(face, i, 0u, n).x;
        for (uint j = j0; j < j1; ++j) b += hemicubeCellCentre(face, 0u, j, n).y;
        a /= float(i1 - i0);
        b /= float(j1 - j0);
        vec3 l = a * right + b * up + forward;
        uint escaped;
        rays += follow(h, eye, l.x * frame.axisX.xyz + l.y * frame.axisY.xyz + l.z * frame.axisZ.xyz, dff,
                       keepsOwn(first), escaped);
        // Its cells are a surface but for what left the scene; a patch that keeps its cells is a
        // surface of its own, and what left along its reflection is the sky seen in it (the host:
        // view = continued - escaped - deposited, HemicubeGpu::readTail).
        if (!keepsOwn(first)) continuedDff += dff;
        escapedDff += escaped;
        for (uint j = j0; j < j1; ++j)
            for (uint i = i0; i < i1; ++i) consume(cellIndex(h, faceRow + j, i), first);
    } else {
        for (uint j = j0; j < j1; ++j)
            for (uint i = i0; i < i1; ++i) {
                uint cell = cellIndex(h, faceRow + j, i);
                uint item = cellItem(cell);
                if (!continued(item)) continue;
                vec2 c = hemicubeCellCentre(face, i, j, n);
                vec3 l = c.x * right + c.y * up + forward;
                uint dff = delta[(faceRow + j) * n + i], escaped;
                rays += follow(h, eye, l.x * frame.axisX.xyz + l.y * frame.axisY.xyz + l.z * frame.axisZ.xyz, dff,
                               keepsOwn(item), escaped);
                if (!keepsOwn(item)) continuedDff += dff;
                escapedDff += escaped;
                consume(cell, item);
            }
    }
    if (rays != 0u) atomicAdd(rayCount[h], rays);
    uint tail = pc.hemicubes * pc.patchCount + h;
    if (continuedDff != 0u) atomicAdd(rows[tail + pc.hemicubes], continuedDff);
    if (escapedDff != 0u) atomicAdd(rows[tail + 2u * pc.hemicubes], escapedDff);
    if (depositedDff != 0u) atomicAdd(rows[tail + 3u * pc.hemicubes], depositedDff);
}
