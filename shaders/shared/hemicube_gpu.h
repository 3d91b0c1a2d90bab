// Layouts of the GPU hemicube (setup, compaction, item-buffer raster, reduction; see
// radiosity/form_factors/gpu/hemicube_gpu.h), shared by C++ and GLSL.
//
// Atlas: one R32_UINT item buffer holding a batch of hemicubes side by side; hemicube h of the
// batch owns the tile x in [h N, h N + N), y in [0, 3N): the top face in rows [0, N), side face f
// (1..4) in rows [N + (f - 1) N/2, N + f N/2). Row-major inside a tile this is exactly the CPU's
// per-cell order (face after face, j * N + i), so tile cell (i, r) has delta form factor r * N + i.
#ifndef LUZ_SHARED_HEMICUBE_GPU_H
#define LUZ_SHARED_HEMICUBE_GPU_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// Item value of a cell that sees nothing or a back face.
const uint kHemicubeNoPatch = 0xFFFFFFFFu;
// The item of a one-sided surface seen from behind: no patch, but a surface (it absorbs; the sky
// is not seen through it, as the CPU hemicube's surfaceView counts it). The reduction adds its
// cells into the hemicube's back-face view, stored after the batch's rows: rows[hemicubes x
// patches + h] (kHemicubeRowsBinding, kHemicubeVisRowsBinding).
const uint kHemicubeBackFace = 0xFFFFFFFEu;
// Words per hemicube after a batch's rows (rows[H N + k H + h], H hemicubes of N items, k below):
// k = 0 the back-face view; with the specular pass (shared/hemicube_specular_gpu.h) k = 1 the delta
// form factors of its continued cells that keep nothing of their own, k = 2 what of those left the
// scene (the sky seen in mirrors and glass), k = 3 every deposit its rays made. All fixed point.
const uint kHemicubeRowTail = 4u;

// Delta form factors are summed as 32-bit fixed point with this many fraction bits: integer
// atomics are associative, so the sums are bitwise reproducible. The host rounds the normalised
// delta form factors so that all cells of one hemicube add up to exactly 2^31 (no overflow).
const uint kHemicubeFixedBits = 31u;

// Reduction: each invocation sums a run of this many consecutive cells of one tile row, issuing
// one atomic per change of patch (neighbouring cells mostly see the same patch).
const uint kHemicubeReduceRun = 16u;
const uint kHemicubeReduceGroupSize = 64u;

// Descriptor bindings (set 0). Setup pass: patches, frames -> setups, seen. Compaction: seen ->
// seen (in place: the ordered list of patches each face sees), draws. Raster pass: setups, seen.
// Reduction: atlas, delta form factors -> rows.
const uint kHemicubePatchesBinding = 0u;  // HemicubePatch[patches]
const uint kHemicubeFramesBinding = 1u;   // HemicubeFrame[hemicubes of the batch]
const uint kHemicubeSetupsBinding = 2u;   // HemicubeSetup[hemicubes * 5 * patches]
const uint kHemicubeDrawsBinding = 3u;    // uint[hemicubes * 5 * 5]: VkDrawIndexedIndirectCommand
const uint kHemicubeSeenBinding = 4u;     // uint[hemicubes * 5 * patches]
const uint kHemicubeCoverageBinding = 5u; // uint[hemicubes * patches]: cells each patch covers before the depth test
const uint kHemicubeCellDeltaBinding = 6u;  // uint[3 N^2]: the same fixed-point delta form factors
const uint kHemicubeAtlasBinding = 0u;    // uimage2D r32ui, GENERAL layout
const uint kHemicubeDeltaBinding = 1u;    // uint[3 N^2]: fixed-point delta form factors
const uint kHemicubeRowsBinding = 2u;     // uint[hemicubes * patches]: fixed-point rows

// The setup pass runs one invocation per (patch, hemicube) for all five faces (seen[] = 1 where a
// face sees the patch); the compaction one invocation per (hemicube, face), which walks seen[] in
// patch order (so depth ties go to the lowest index, as on the CPU), rewrites it into the list of
// patches seen and sets the face's indirect draw. No barriers: cheap on CPU devices too.
const uint kHemicubeSetupGroupSize = 64u;
const uint kHemicubeCompactGroupSize = 8u;
const uint kHemicubeDrawWords = 5u;  // sizeof(VkDrawIndexedIndirectCommand) / 4

// Compute rasterizer (--hemicube-raster compute, radiosity/form_factors/gpu/hemicube_visibility.h): the setup pass
// appends each (hemicube, face, polygon) it keeps to a work list, by the cells its box proposes;
// the raster pass tests those cells with the CPU's edge functions and inverse depth and keeps, per
// cell of a visibility buffer, the minimum of one 64-bit key: high word ~bits(inverse depth) (the
// nearest wins), low word polygon << 1 | back face (on a depth tie the first drawn wins, as the
// CPU's strict comparison in drawing order keeps it). Without 64-bit atomics, two 32-bit passes
// write the same two words: depth, then the polygon at equal depth. The reduction reads the low
// word (little-endian: word 2 c of the buffer for cell c).
const uint kHemicubeSmallWorkBinding = 7u;   // uint[hemicubes * 5 * polygons]: setup slots, small boxes
const uint kHemicubeLargeWorkBinding = 8u;   // uint[hemicubes * 5 * polygons]: setup slots, large boxes
const uint kHemicubeRasterArgsBinding = 9u;  // uint[8]: the two lists' dispatch sizes and counts
const uint kHemicubeVisibilityBinding = 10u; // uint[2 * hemicubes * 3 N^2]: (polygon word, depth word) per cell
const uint kHemicubeVisRowsBinding = 11u;    // uint[hemicubes * patches]: fixed-point rows
const uint kHemicubeVisibilityBindings = 12u;
// Boxes of more cells go to a list of their own (each box is one invocation either way), so the
// lanes that run together have loops of similar length; most boxes cover a few cells.
const uint kHemicubeSmallBoxCells = 32u;
const uint kHemicubeVisibilityGroupSize = 64u;
const uint kHemicubeMaxRasterGroups = 4096u;  // per list; the invocations stride over longer lists
// Raster arguments: two VkDispatchIndirectCommand (x, y, z) each followed by its list's length.
const uint kHemicubeSmallArgs = 0u;
const uint kHemicubeLargeArgs = 4u;
const uint kHemicubeKeyNone = 0xFFFFFFFFu;  // both words of a cell nothing covers
// A cell's key, from the depth word alone being strictly greater, cannot win: the raster pass reads
// it before its atomic (most cells lose).

// Raster pass: pass 0 one 64-bit atomicMin per cell; without 64-bit atomics pass 1 (depth) then
// pass 2 (polygon at equal depth). large: 0 the small list (an invocation a box), 1 the large.
struct HemicubeVisibilityPush {
    uint polygonCount;
    uint resolution;  // N
    float cell;       // 2 / N
    uint coverage;    // 1: add every covered front-face cell (before the depth test) to coverage[patch]
    uint patchCount;  // items (coverage entries per hemicube)
    uint pass;
    uint large;
    uint pad;
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeVisibilityPush) == 32, "push constant layout");
#endif

// One polygon as uploaded once (a patch is one polygon, a grouped patch several).
struct HemicubePatch {
    vec4 corner[4];  // xyz: world corners, counter-clockwise about the normal
    vec4 normal;     // xyz: unit normal
    vec4 centre;     // xyz: a point on its plane (the patch centre for a one-polygon patch)
    uvec4 info;      // x: corner count (3 or 4); y: its patch (the item it writes)
};
#ifdef __cplusplus
static_assert(sizeof(HemicubePatch) == 112, "storage buffer layout");
#endif

// One hemicube of a batch, exactly the CPU's frame and eye (computed on the host).
struct HemicubeFrame {
    vec4 eye;    // xyz: patch centre + normal * eyeOffset
    vec4 axisX;  // xyz: rotated tangent
    vec4 axisY;  // xyz: normal x tangent
    vec4 axisZ;  // xyz: the patch normal
    uvec4 info;  // x: the sending patch (never drawn); y: 1 = its row is cached, draw nothing;
                 // z: items x .. x + z - 1 are not drawn (0 or 1: only x; patches and elements);
                 // w: the shooter (its row in the shooter mode's cache)
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeFrame) == 80, "storage buffer layout");
#endif

// What the setup pass finds for one (hemicube, face, patch) the face sees: a padded screen-space
// box that proposes cells (drawn as one quad) and the CPU's exact tests, which the fragment stage
// applies to each cell centre (a, b): inside iff every edge has e = x a + (y b + z) >= 0
// (inclusive edge) or > 0; then inverse depth w = x a + (y b + z) from `depth`.
const uint kHemicubeMaxEdges = 4u;  // the patch's (clipped) edges that can reject a cell
struct HemicubeSetup {
    vec4 box;                        // face coordinates (a0, b0, a1, b1)
    vec4 edge[kHemicubeMaxEdges];    // xyz: the CPU's edge function coefficients
    vec4 depth;                      // xyz: the CPU's inverse-depth coefficients
    uvec4 info;                      // x: item (patch, or kHemicubeBackFace for a back face);
                                     // y: edge count | inclusive edge k at bit 8 + k;
                                     // z, w (compute rasterizer): the cells whose centres lie in
                                     // the box, i0 | i1 << 16 and j0 | j1 << 16 (face cells)
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeSetup) == 112, "storage buffer layout");
#endif

// Setup and compaction passes.
struct HemicubeSetupPush {
    uint polygonCount;  // HemicubePatch entries (setups and seen flags per face)
    uint hemicubes;   // in this batch
    float near;       // the CPU's near plane, metres
    float cell;       // 2 / N
    uint resolution;  // N (the compute rasterizer's cell ranges)
    float planeEpsilon;  // HemicubeCpu::planeEpsilon: a plane this near the eye has no solid angle
    uint pad1, pad2;
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeSetupPush) == 32, "push constant layout");
#endif

// Flat attributes from the raster pass's vertex stage to its fragment stage (a setup's tests).
const uint kHemicubeInfoLocation = 0u;   // uvec2: HemicubeSetup::info.xy
const uint kHemicubeEdgeLocation = 1u;   // vec3[kHemicubeMaxEdges]: edges, locations 1..4
const uint kHemicubeDepthLocation = 5u;  // vec3: inverse depth plane

// One face of one hemicube (one draw).
struct HemicubeRasterPush {
    uint face;        // 0 top, 1..4 sides
    uint setupBase;   // (hemicube * 5 + face) * polygons: the face's first setup
    uint originX;     // the face's first atlas column
    uint originY;     // the face's first atlas row
    float cell;       // 2 / N
    float depthScale; // a power of two <= near / 2: stored depth = inverse depth * depthScale
    uint coverage;    // 1: also add every covered cell (before the depth test) to coverage[patch]
    uint resolution;  // N
    uint coverageBase;  // this hemicube's coverage entries start here (hemicube of the batch x items)
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeRasterPush) == 36, "push constant layout");
#endif

struct HemicubeReducePush {
    uint resolution;  // N
    uint patchCount;  // row length
    uint hemicubes;   // tiles in this batch
    uint runsPerRow;  // ceil(N / kHemicubeReduceRun)
};
#ifdef __cplusplus
static_assert(sizeof(HemicubeReducePush) == 16, "push constant layout");
#endif

// Frame of a hemicube whose patch the GPU chose (progressive refinement's shooter).
// The shooters are the patches themselves, or, with patches and elements, coarse patches over a
// mesh of elements (their frames in HemicubePatch: info.z, info.w the items not drawn).
struct HemicubeShooterPush {
    float eyeOffset;  // metres along the normal
    uint patchCount;  // items drawn: the row length
    uint useCache;    // 1: rows of earlier shots of the same shooter are kept and reused
    uint resolution;  // N
    uint polygonCount;  // what the setup pass walks
    uint shooterCount;  // shooters (ShotState::shooter >= this: the solve has stopped)
    uint pad1, pad2;
};

// Indirect dispatch sizes the shooter kernel writes for the hemicube passes of its shot: zero
// groups when the row is cached, so a repeated shooter costs no set-up, compaction or reduction.
// uvec4 each (x, y, z, pad): setup, compaction, reduction.
const uint kHemicubeIndirectSetup = 0u;
const uint kHemicubeIndirectCompact = 1u;
const uint kHemicubeIndirectReduce = 2u;
#ifdef __cplusplus
static_assert(sizeof(HemicubeShooterPush) == 32, "push constant layout");
#endif

LUZ_NAMESPACE_END

#endif
