#version 450
// Hemicube compute rasterizer: the setup pass's boxes into a visibility buffer, each cell tested with the CPU's edge functions and inverse depth, the nearest kept by an atomic minimum of (depth, polygon).
//
// As visibility-buffer and micro-polygon rasterizers do (Burns & Hunt, "The Visibility Buffer",
// JCGT 2013; Laine & Karras, "High-Performance Software Rasterization on GPUs", HPG 2011): no
// vertex stage, no render pass, no late depth writes. Every box takes one invocation (see main).
#extension GL_GOOGLE_include_directive : require
#ifdef LUZ_INT64_ATOMICS
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#endif
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"

layout(local_size_x = kHemicubeVisibilityGroupSize) in;
layout(set = 0, binding = kHemicubeSetupsBinding, std430) readonly buffer Setups { HemicubeSetup setups[]; };
layout(set = 0, binding = kHemicubeCoverageBinding, std430) buffer Coverage { uint coverage[]; };
layout(set = 0, binding = kHemicubeCellDeltaBinding, std430) readonly buffer CellDelta { uint cellDelta[]; };
layout(set = 0, binding = kHemicubeSmallWorkBinding, std430) readonly buffer SmallWork { uint smallWork[]; };
layout(set = 0, binding = kHemicubeLargeWorkBinding, std430) readonly buffer LargeWork { uint largeWork[]; };
layout(set = 0, binding = kHemicubeRasterArgsBinding, std430) readonly buffer RasterArgs { uint rasterArgs[]; };
#ifdef LUZ_INT64_ATOMICS
layout(set = 0, binding = kHemicubeVisibilityBinding, std430) buffer Visibility { uint64_t visibility[]; };
#else
layout(set = 0, binding = kHemicubeVisibilityBinding, std430) buffer Visibility { uint visibility[]; };
#endif
layout(push_constant) uniform Push { HemicubeVisibilityPush pc; };

// Cells [first, total) of the setup's box in steps of `step`, row-major within the box.
void rasterBox(uint slot, uint first, uint step) {
    const uint perHemicube = kHemicubeFaces * pc.polygonCount;
    const uint h = slot / perHemicube;
    const uint face = (slot % perHemicube) / pc.polygonCount;
    const uint polygon = slot % pc.polygonCount;
    const uint n = pc.resolution;
    const uvec4 info = setups[slot].info;
    // The four edges side by side (no indexed local array: on a CPU device that is memory per
    // lane); an unused edge is 0 a + (0 b + 1) = 1, which passes.
    const uint edgeCount = info.y & 0xFFu;
    vec4 ex = vec4(0.0), ey = vec4(0.0), ez = vec4(1.0);
    for (uint k = 0u; k < kHemicubeMaxEdges; ++k) {
        if (k >= edgeCount) break;
        const vec4 e = setups[slot].edge[k];
        ex[k] = e.x;
        ey[k] = e.y;
        ez[k] = e.z;
    }
    const bvec4 inclusive = bvec4((info.y & (1u << 8u)) != 0u, (info.y & (1u << 9u)) != 0u,
                                  (info.y & (1u << 10u)) != 0u, (info.y & (1u << 11u)) != 0u);
    const vec3 depth = setups[slot].depth.xyz;
    const bool backFace = info.x == kHemicubeBackFace;
    const uint low = (polygon << 1u) | (backFace ? 1u : 0u);
    const float lowerB = face == kHemicubeTopFace ? -1.0 : 0.0;
    const uint i0 = info.z & 0xFFFFu, i1 = info.z >> 16u, j0 = info.w & 0xFFFFu, j1 = info.w >> 16u;
    const uint width = i1 - i0 + 1u, total = width * (j1 - j0 + 1u);
    // The tile layout of shared/hemicube_gpu.h: the face's first row within hemicube h's 3N rows.
    const uint faceRow = face == kHemicubeTopFace ? 0u : n + (face - 1u) * (n / 2u);
    const uint tileBase = (h * 3u * n + faceRow) * n;  // cell (i, j) of the face is tileBase + j n + i
    const uint deltaBase = faceRow * n;
    const uint stepI = step % width, stepJ = step / width;
    uint i = i0 + first % width, j = j0 + first / width;
    uint covered = 0u;
    // Two loops, each well under lavapipe's 65 535 iterations per loop, however large the box.
    for (uint chunk = first; chunk < total; chunk += 4096u * step) {
        const uint end = min(total, chunk + 4096u * step);
        for (uint c = chunk; c < end; c += step) {
            // The cell centre as hemicubeCellCentre computes it, then the CPU's edge test and
            // inverse depth, operation for operation (hemicube.frag does the same).
            precise float a = -1.0 + (float(i) + 0.5) * pc.cell;
            precise float b = lowerB + (float(j) + 0.5) * pc.cell;
            precise vec4 rowTerm = ey * b + ez;
            precise vec4 e = ex * a + rowTerm;
            const bool inside = all(mix(greaterThan(e, vec4(0.0)), greaterThanEqual(e, vec4(0.0)), inclusive));
            precise float wRow = depth.y * b + depth.z;
            precise float w = depth.x * a + wRow;
            // A back face is one float step farther (the CPU's nextafter towards 0); 0 and below
            // lose against the CPU's cleared depth.
            uint bits = floatBitsToUint(w) - (backFace ? 1u : 0u);
            if (inside && w > 0.0 && bits != 0u) {
                if (pc.coverage != 0u && !backFace && pc.pass != 2u) covered += cellDelta[deltaBase + j * n + i];
                const uint key = ~bits;  // nearer (larger inverse depth) is smaller
                const uint cell = tileBase + j * n + i;
#ifdef LUZ_INT64_ATOMICS
                // Read the depth word first: one that is already nearer (depth only ever
                // decreases, so any word read is at least the current one) needs no atomic.
                if (key <= uint(visibility[cell] >> 32u))
                    atomicMin(visibility[cell], (uint64_t(key) << 32u) | uint64_t(low));
#else
                if (pc.pass == 1u) {
                    if (key < visibility[2u * cell + 1u]) atomicMin(visibility[2u * cell + 1u], key);
                } else if (visibility[2u * cell + 1u] == key) {
                    atomicMin(visibility[2u * cell], low);
                }
#endif
            }
            i += stepI;
            j += stepJ;
            if (i > i1) {
                i -= width;
                ++j;
            }
        }
    }
    if (covered != 0u) atomicAdd(coverage[h * pc.patchCount + info.x], covered);
}

// One invocation per box, its cells in order: on lavapipe this measured 9x faster than a workgroup
// striding over a large box (per-workgroup cost) and 2x faster than the fixed-function draw. The
// large boxes have their own list, so that the lanes running together have loops of similar length.
void main() {
    const uint count = rasterArgs[(pc.large == 0u ? kHemicubeSmallArgs : kHemicubeLargeArgs) + 3u];
    const uint stride = gl_NumWorkGroups.x * kHemicubeVisibilityGroupSize;
    for (uint k = gl_GlobalInvocationID.x; k < count; k += stride)
        rasterBox(pc.large == 0u ? smallWork[k] : largeWork[k], 0u, 1u);
}
