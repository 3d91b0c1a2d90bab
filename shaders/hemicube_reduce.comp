#version 450
// Hemicube reduction: adds each item-buffer (or visibility-buffer) cell's fixed-point delta form factor to its patch's row entry.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube_gpu.h"

layout(local_size_x = kHemicubeReduceGroupSize) in;
#ifdef LUZ_VISIBILITY
// The compute rasterizer's visibility buffer: the polygon word of each cell's key, then its patch.
layout(set = 0, binding = kHemicubeVisibilityBinding, std430) buffer Visibility { uint visibility[]; };
layout(set = 0, binding = kHemicubePatchesBinding, std430) readonly buffer Patches { HemicubePatch patches[]; };
layout(set = 0, binding = kHemicubeCellDeltaBinding, std430) readonly buffer Delta { uint delta[]; };
layout(set = 0, binding = kHemicubeVisRowsBinding, std430) buffer Rows { uint rows[]; };
// Reads a cell and clears it for the next batch (both words: nothing covers it), so the
// visibility buffer is filled once, at creation, instead of before every batch.
uint cellItem(uint h, uint i, uint r, uint n) {
    const uint cell = (h * 3u * n + r) * n + i;
    const uint low = visibility[2u * cell];
    visibility[2u * cell] = kHemicubeKeyNone;
    visibility[2u * cell + 1u] = kHemicubeKeyNone;
    if (low == kHemicubeKeyNone) return kHemicubeNoPatch;
    return (low & 1u) != 0u ? kHemicubeBackFace : patches[low >> 1u].info.y;
}
#else
layout(set = 0, binding = kHemicubeAtlasBinding, r32ui) uniform readonly uimage2D atlas;
layout(set = 0, binding = kHemicubeDeltaBinding, std430) readonly buffer Delta { uint delta[]; };
layout(set = 0, binding = kHemicubeRowsBinding, std430) buffer Rows { uint rows[]; };
uint cellItem(uint h, uint i, uint r, uint n) { return imageLoad(atlas, ivec2(h * n + i, r)).r; }
#endif
layout(push_constant) uniform Push { HemicubeReducePush pc; };

// x: (tile row, run) flattened, y: hemicube of the batch. Integer atomics make the sums exact
// and independent of the order invocations run in.
void main() {
    const uint n = pc.resolution;
    const uint h = gl_GlobalInvocationID.y;
    const uint slot = gl_GlobalInvocationID.x;
    if (h >= pc.hemicubes || slot >= 3u * n * pc.runsPerRow) return;
    const uint r = slot / pc.runsPerRow;
    const uint i0 = (slot % pc.runsPerRow) * kHemicubeReduceRun;
    const uint i1 = min(i0 + kHemicubeReduceRun, n);
    const uint rowBase = h * pc.patchCount;
    uint current = kHemicubeNoPatch;
    uint sum = 0u, back = 0u;
    for (uint i = i0; i < i1; ++i) {
        uint item = cellItem(h, i, r, n);
        if (item == kHemicubeBackFace) {
            back += delta[r * n + i];
            item = kHemicubeNoPatch;
        }
        if (item >= pc.patchCount) item = kHemicubeNoPatch;
        if (item != current) {
            if (current != kHemicubeNoPatch) atomicAdd(rows[rowBase + current], sum);
            current = item;
            sum = 0u;
        }
        if (item != kHemicubeNoPatch) sum += delta[r * n + i];
    }
    if (current != kHemicubeNoPatch) atomicAdd(rows[rowBase + current], sum);
    if (back != 0u) atomicAdd(rows[pc.hemicubes * pc.patchCount + h], back);
}
