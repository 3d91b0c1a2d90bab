// Layouts of the GPU hemicube's specular pass (shaders/hemicube_specular.comp; radiosity/
// form_factors/hemicube_specular_gpu.h), shared by C++ and GLSL: the extended form factors'
// device twin of HemicubeCpu::gatherCells and SpecularPaths::walk (specular_paths.h).
#ifndef LUZ_SHARED_HEMICUBE_SPECULAR_GPU_H
#define LUZ_SHARED_HEMICUBE_SPECULAR_GPU_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// One invocation per block of cells (SpecularPathOptions::blockCells square) of one face of one
// hemicube of the batch.
const uint kSpecularGroupSize = 64u;
// The deepest tree the pass follows: --max-depth's own limit (kMaxSpecularDepth, specular_paths.h).
// Depth first, each level leaves at most one sibling pending: --max-depth + 2 entries, the size of
// the pass's stack, a specialisation constant (kSpecularSpecStack), so a pipeline holds the stack
// its depth needs and no more (private memory: registers on a GPU).
const uint kSpecularMaxDepth = 64u;
const uint kSpecularSpecStack = 0u;  // constant_id of the stack's size
const uint kSpecularDefaultStack = 18u;  // the pipeline's size before specialisation (--max-depth 16)
// The largest block side (its cells' centres are averaged in a fixed loop).
const uint kSpecularMaxBlock = 8u;

// Storage buffer bindings (set 0), std430.
const uint kSpecularVisibilityBinding = 0u;  // the compute rasterizer's visibility buffer (read; cells continued cleared)
const uint kSpecularPolygonsBinding = 1u;    // HemicubePatch per polygon drawn (info.y: its patch)
const uint kSpecularFramesBinding = 2u;      // HemicubeFrame per hemicube of the batch
const uint kSpecularDeltaBinding = 3u;       // uint[3 N^2]: fixed-point delta form factors
const uint kSpecularRowsBinding = 4u;        // uint[hemicubes x patches]: the fixed-point rows (atomic adds), then the tail (kHemicubeRowTail)
const uint kSpecularCornersBinding = 5u;     // vec4 per corner, 3 per triangle of the path soup
const uint kSpecularTrianglesBinding = 6u;   // uvec2 per triangle: its patch, flags (kSpecularFrontOnly)
const uint kSpecularNodesBinding = 7u;       // BvhNode of the path soup's BVH
const uint kSpecularIndicesBinding = 8u;     // its triangle indices
const uint kSpecularPatchesBinding = 9u;     // SpecularPatchGpu per patch
const uint kSpecularShadingBinding = 10u;    // uint per triangle: its first shading normal, or kSpecularFlat
const uint kSpecularNormalsBinding = 11u;    // vec4 per smooth triangle corner: unit shading normal
const uint kSpecularRaysBinding = 12u;       // uint[hemicubes of the batch]: rays cast (added)
const uint kSpecularThroughBinding = 13u;    // uint[hemicubes x patches]: the same deposits alone (the rows' specular part)
// With tinting mirrors or glass (HemicubeSpecularPush::channels 3): each channel's deposits,
// uint[3 x hemicubes x patches], channel c's at (c hemicubes + h) patches + j. The rows and
// `through` then get their Rec. 709 luminance, as HemicubeCpu's one-channel rows.
const uint kSpecularChannelsBinding = 14u;
const uint kSpecularBindings = 15u;

const uint kSpecularFrontOnly = 1u;  // TriangleSoup kFrontOnly: a double-sided surface's twin
const uint kSpecularFlat = 0xffffffffu;

// What a ray meeting patch p does (SpecularPaths' per-patch tables and the material's k's).
struct SpecularPatchGpu {
    vec4 metal;  // rgb: a metal's k_r; a: the dielectric weight (0: no glass)
    vec4 tint;   // rgb: the transmission tint; a: the index of refraction
    uvec4 info;  // x: specular (continued); y: keeps its own cells (a diffuse or emitting part); z, w: 0
};
#ifdef __cplusplus
static_assert(sizeof(SpecularPatchGpu) == 48, "storage buffer layout");
#endif

struct HemicubeSpecularPush {
    uint resolution;   // N
    uint patchCount;   // row length
    uint hemicubes;    // in this batch
    uint block;        // cells a side of a block that takes one ray (1 ... kSpecularMaxBlock)
    uint maxDepth;     // specular bounces a cell's ray may take
    float minWeight;   // a branch whose product of k's (max channel) falls below is cut
    float offsetScale; // the path soup's offsetScale (raytrace/accel/ray.h)
    uint nodeCount;    // BVH nodes (0: no triangles)
    uint channels;     // 1 (grey paths) or 3 (kSpecularChannelsBinding written)
    uint pad0, pad1, pad2;
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeSpecularPush) == 48, "push constant layout");
#endif

LUZ_NAMESPACE_END

#endif
