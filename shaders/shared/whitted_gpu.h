// Layouts of the GPU Whitted tracer (shaders/whitted.comp), shared by C++ and GLSL: bindings,
// limits, the per-material and per-pixel records. The scene arrays are TraceScene's, uploaded as
// they are (one entry per PatchMesh triangle); accelerator nodes are the CPU's, as built.
#ifndef LUZ_SHARED_WHITTED_GPU_H
#define LUZ_SHARED_WHITTED_GPU_H

#include "shared/lang.h"
#include "shared/punctual.h"

LUZ_NAMESPACE_BEGIN

// One invocation per specular pixel, from a compacted list of them in pixel order (so every SIMD
// lane of lavapipe's 8-wide execution has a tree to walk, and neighbours in a workgroup are
// neighbouring pixels, which take similar paths through the accelerator).
const uint kWhittedGroupSize = 64u;
// The deepest ray tree the shader supports (--max-depth); luz refuses more on the GPU. The tree is
// walked depth first, popping one ray and pushing at most two per level, so a stack of
// kWhittedMaxDepth + 1 entries never overflows.
const uint kWhittedMaxDepth = 16u;
const uint kWhittedStackSize = kWhittedMaxDepth + 1u;
// BVH traversal stack: Bvh::build caps the depth at kBvhMaxDepth = 60 (raytrace/accel/bvh.h).
const uint kWhittedBvhStackSize = 64u;
// The grid's per-ray mailbox of recently tested triangles (as the CPU grid's).
const uint kWhittedMailboxSize = 8u;

// Triangle flag bits (TriangleSoup::flags): only the front side can be hit.
const uint kWhittedFrontOnly = 1u;

// Storage buffer bindings (set 0), all std430.
const uint kWhittedBindingVisibility = 0u;  // uvec4 per pixel: the raster pass's visibility buffer
const uint kWhittedBindingParams = 1u;      // one WhittedParams
const uint kWhittedBindingCorners = 2u;     // vec4 per corner, 3 per triangle (xyz world, metres)
const uint kWhittedBindingTriangles = 3u;   // uvec2 per triangle: material, flags
const uint kWhittedBindingRadiance = 4u;    // vec4 per corner: I_local = B / pi (rgb)
const uint kWhittedBindingMaterials = 5u;   // WhittedMaterial per material
const uint kWhittedBindingNodes = 6u;       // bvh: BvhNode; none: ObjectBox; grid: cell offsets (uint)
const uint kWhittedBindingIndices = 7u;     // bvh/none: triangle indices; grid: cell triangles
const uint kWhittedBindingOutput = 8u;      // vec4 per listed pixel (as Pixels): rgb radiance, a = 1 where traced
const uint kWhittedBindingCounters = 9u;    // WhittedPixelCounters per listed pixel
const uint kWhittedBindingPixels = 10u;     // uint per traced pixel: its index y * width + x, ascending
// A list entry that names no pixel: luz view pads its device-made list to whole groups with it.
const uint kWhittedNoPixel = 0xffffffffu;
// Punctual lights' highlights (Haines & Greenberg 1986's light buffers for point and spot lights, a
// BVH for directional ones), all built on the CPU by ShadowTester (raytrace/light/shadow_rays.h) and
// uploaded as built, so each shadow ray tests the CPU's candidates in the CPU's order.
const uint kWhittedBindingLights = 11u;        // WhittedLight per light (params.counts.y of them)
const uint kWhittedBindingLightCells = 12u;    // uint: every light's 6 res^2 + 1 cell starts, absolute
const uint kWhittedBindingLightEntries = 13u;  // uvec2 per listed triangle: index, nearest distance (bits)
const uint kWhittedBindingShadowNodes = 14u;   // BvhNode of the directional lights' BVH
const uint kWhittedBindingShadowIndices = 15u; // its triangle indices
// Textures (shared/texture.h, scene/texture_pack.h): textured triangles show irradiance x texel
// reflectance + texel emission, as the raster pass does. Their Radiance entries hold H / pi, and
// the alpha of their first corner's entry is 1 + their TexturePack material (0: untextured; a
// float, exact below 2^24, so no bit pattern can be flushed as a denormal).
const uint kWhittedBindingTexels = 16u;           // uint per texel (RGBA8, sRGB-encoded)
const uint kWhittedBindingTextureRecords = 17u;   // TextureRecord per texture
const uint kWhittedBindingTextureMaterials = 18u; // RasterMaterial per material
const uint kWhittedBindingCornerUv = 19u;         // vec4 per corner: base colour uv, emissive uv
// `--direct pixel` (shared/direct_sampling.h): the area emitters to sample; their shadow rays and
// the sky's go through the shadow BVH (built for them as for directional lights).
const uint kWhittedBindingEmitters = 20u;        // EmitterRange per emitter (params.direct.z of them)
const uint kWhittedBindingEmitterEntries = 21u;  // EmitterEntry per emissive triangle
const uint kWhittedBindingTriangleEmitter = 22u; // uint per triangle: its EmitterRange, or kNoEmitter
// Shading normals (raytrace/shading_normals.h): per triangle the first of its three corner normals
// in ShadingNormals, or kWhittedFlat (every entry, when nothing is curved).
const uint kWhittedBindingTriangleShading = 23u;  // uint per triangle
const uint kWhittedBindingShadingNormals = 24u;   // vec4 per corner of a smooth triangle (xyz unit, front side)
const uint kWhittedFlat = 0xffffffffu;
// `--direct pixel`'s cosine rays: the BVH of the emissive triangles alone (emitterBvh in
// raytrace/light/pixel_direct.h; params.share.z nodes, 0: the pass's own closest hit instead).
const uint kWhittedBindingEmitterNodes = 25u;    // BvhNode
const uint kWhittedBindingEmitterIndices = 26u;  // its triangle indices (the scene's)
const uint kWhittedBindingCount = 27u;

// Specialisation constants (constant_id k, one 32-bit bool each): which of the shader's optional
// parts the tracer's scene and options can reach, fixed when its pipeline is made. A part switched
// off is code the runtime test would skip anyway (no light, no texture...), but lavapipe inlines
// every function at every call site before it drops dead code, and compiles the rest: making the
// pipeline took ~0.2 s of CPU with every part in, against ~0.05 s before --direct pixel's code
// came (docs/ray_pass.md). --direct pixel itself is a build of its own (LUZ_DIRECT_PIXEL in
// whitted.comp): code that is not in the SPIR-V costs lavapipe nothing at all. Defaults: all on.
const uint kWhittedSpecLights = 0u;    // punctual lights: highlights and their exact direct light
const uint kWhittedSpecEmitters = 1u;  // area emitters: direct light's area samples and cosine rays
const uint kWhittedSpecSky = 2u;       // a sky: direct light's visibility rays towards it
const uint kWhittedSpecTextures = 3u;  // textured triangles (localRadiance's texel lookups)
const uint kWhittedSpecCount = 4u;

// Ideal specular terms of a material (Material in scene/scene.h).
struct WhittedMaterial {
    vec4 metalReflectance;   // rgb: m c (metals reflect it at every angle); a: dielectricWeight (1 - m) t
    vec4 transmissionTint;   // rgb: c; a: ior
    uvec4 flags;             // x: 1 if specular (k_r or k_t above zero), y: 1 if it emits
    vec4 highlight;          // x: the highlight lobe's exponent, highlightExponent(roughness) (shared/punctual.h)
    vec4 diffuse;            // rgb: rho, what direct light at a point reflects (--direct pixel)
};

// One punctual light: what the shared light code reads, and where its light buffer lies.
struct WhittedLight {
    PunctualLightData data;
    uvec4 cells;   // x: first of its cells in LightCells; y: cells per face side (0: directional, the BVH)
};

// Everything one dispatch needs besides the arrays. The camera is given as the CPU's
// primaryRay (raytrace/whitted_cpu.cpp) computes it, so both make the same eye directions.
struct WhittedParams {
    vec4 cameraPosition;   // xyz
    vec4 cameraForward;    // xyz unit; w: tan(yfov / 2)
    vec4 cameraRight;      // xyz unit; w: aspect (width / height)
    vec4 cameraUp;         // xyz unit
    vec4 gridBoundsMin;    // grid only: UniformGrid::boundsMin
    vec4 gridBoundsMax;    // grid only
    vec4 gridCellSize;     // grid only
    vec4 gridInvCellSize;  // grid only
    uvec4 gridResolution;  // grid only: cells per axis (0: empty)
    uvec4 image;           // width, height, maxDepth, triangle count
    uvec4 counts;          // x: objects (none) or nodes (bvh); y: punctual lights; z: shadow BVH nodes;
                           // w: 1 = write no per-pixel counters (luz view: nothing reads them)
    vec4 weights;          // x: minWeight, y: the scene's ray offset scale (offsetScale in raytrace/accel/ray.h),
                           // z: where shadow rays end, as a fraction of the way to a point light (kShadowRayEnd)
    vec4 sky;              // rgb: the radiance a ray that leaves the scene returns (the uniform sky; 0: black)
    uvec4 direct;          // x: 1 for --direct pixel, y: light samples per emitter, z: emitters; w: the
                           // subpixel sample's seed base (directSeedBase, render/raster/subpixel.h)
    vec4 subpixel;         // xy: where in its pixel the primary ray passes (pixels from the top-left
                           // corner; 0.5, 0.5: the centre), as the raster pass drew the visibility buffer
    uvec4 share;           // x: the sample's slot in its pixel's set of light samples, y: the set's
                           // slots (directSlot, directSlots; 0 of 1: a set of its own); z: the
                           // emitter BVH's nodes (kWhittedBindingEmitterNodes; 0: none)
};

// Push constants: the range of the pixel list this dispatch covers (the host splits big lists
// into bands so no submission runs near the fence timeout).
struct WhittedPush {
    uint firstItem;
    uint itemCount;
};

// What one pixel's ray tree cost and did (summed on the host, in pixel order: deterministic).
struct WhittedPixelCounters {
    uvec4 work;      // rays cast, box tests, triangle tests, grid cells visited
    uvec4 branches;  // reflection rays, transmission rays, total internal reflections, cut by weight
    uvec4 more;      // x: cut by depth, y: 1 if the pixel was traced (its visible triangle is specular, or
                     // any with --direct pixel), z: direct-light shadow and sky rays, w: their triangle tests
    uvec4 shadow;    // highlight shadow rays, their triangle tests, their box tests (BVH), highlights added
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::WhittedMaterial) == 80);
static_assert(sizeof(luz::shared::WhittedLight) == 80);
static_assert(sizeof(luz::shared::WhittedParams) == 256);
static_assert(sizeof(luz::shared::WhittedPixelCounters) == 64);
static_assert(sizeof(luz::shared::WhittedPush) == 8);
#endif

#endif
