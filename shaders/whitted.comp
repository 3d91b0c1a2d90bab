#version 450
// Whitted ray tracing in a compute shader (Whitted 1980, "An Improved Illumination Model for Shaded
// Display"), one invocation per specular pixel, starting from the raster pass's visibility buffer: the
// first hit is the visible triangle at its barycentrics, seen along the eye ray through the pixel.
// I = I_local + k_r I_r + k_t I_t walked with an explicit stack (no recursion); I_local is the
// radiosity interpolated from the corners as radiance B / pi (Wallace et al. 1987's two passes).
// The same rules as the CPU twin (app/raytrace/whitted_cpu.cpp), line for line; the ray arithmetic
// is the CPU's own (shared/ray_math.h). Built once per accelerator:
// LUZ_ACCEL_BVH (binned-SAH BVH, Wald 2007, ordered traversal), LUZ_ACCEL_GRID (uniform grid,
// 3D-DDA of Amanatides & Woo 1987), LUZ_ACCEL_NONE (object boxes, then every triangle); each
// again with LUZ_DIRECT_PIXEL for tracers made with --direct pixel (their direct light code).
// Punctual lights add a highlight at specular hits behind a shadow ray (shared/punctual.h, the CPU's
// code): through each point or spot light's light buffer (Haines & Greenberg 1986), through a BVH
// for directional lights, both the CPU's as built, so every build casts the CPU's shadow rays.
#extension GL_GOOGLE_include_directive : require
#include "shared/direct_sampling.h"
#include "shared/punctual.h"
#include "shared/raster.h"
#include "shared/ray_math.h"
#include "shared/texture.h"
#include "shared/whitted_gpu.h"
#include "shared/bvh_trace.h"

#if !defined(LUZ_ACCEL_BVH) && !defined(LUZ_ACCEL_GRID) && !defined(LUZ_ACCEL_NONE)
#error "whitted.comp: define one of LUZ_ACCEL_BVH, LUZ_ACCEL_GRID, LUZ_ACCEL_NONE"
#endif

layout(local_size_x = kWhittedGroupSize) in;

// The optional parts this pipeline holds (shared/whitted_gpu.h): each guards its runtime test, so
// switched off it removes code the test would skip, never a result. --direct pixel's code is a
// build of its own (LUZ_DIRECT_PIXEL): left out of the SPIR-V, lavapipe never parses or inlines it.
layout(constant_id = kWhittedSpecLights) const bool kHasLights = true;
layout(constant_id = kWhittedSpecEmitters) const bool kHasEmitters = true;
layout(constant_id = kWhittedSpecSky) const bool kHasSky = true;
layout(constant_id = kWhittedSpecTextures) const bool kHasTextures = true;

layout(std430, binding = kWhittedBindingVisibility) readonly buffer Visibility { uvec4 visibility[]; };
layout(std430, binding = kWhittedBindingParams) readonly buffer Params { WhittedParams params; };
layout(std430, binding = kWhittedBindingCorners) readonly buffer Corners { vec4 corners[]; };
layout(std430, binding = kWhittedBindingTriangles) readonly buffer Triangles { uvec2 triangles[]; };
layout(std430, binding = kWhittedBindingRadiance) readonly buffer Radiance { vec4 cornerRadiance[]; };
layout(std430, binding = kWhittedBindingMaterials) readonly buffer Materials { WhittedMaterial materials[]; };
#ifdef LUZ_ACCEL_GRID
layout(std430, binding = kWhittedBindingNodes) readonly buffer Nodes { uint cellOffsets[]; };
#else
layout(std430, binding = kWhittedBindingNodes) readonly buffer Nodes { Box nodes[]; };
#endif
layout(std430, binding = kWhittedBindingIndices) readonly buffer Indices { uint indices[]; };
layout(std430, binding = kWhittedBindingOutput) writeonly buffer Output { vec4 outRadiance[]; };
layout(std430, binding = kWhittedBindingCounters) writeonly buffer Counters { WhittedPixelCounters outCounters[]; };
layout(std430, binding = kWhittedBindingPixels) readonly buffer Pixels { uint pixels[]; };
layout(std430, binding = kWhittedBindingLights) readonly buffer Lights { WhittedLight lights[]; };
layout(std430, binding = kWhittedBindingLightCells) readonly buffer LightCells { uint lightCells[]; };
layout(std430, binding = kWhittedBindingLightEntries) readonly buffer LightEntries { uvec2 lightEntries[]; };
layout(std430, binding = kWhittedBindingShadowNodes) readonly buffer ShadowNodes { Box shadowNodes[]; };
layout(std430, binding = kWhittedBindingShadowIndices) readonly buffer ShadowIndices { uint shadowIndices[]; };
layout(std430, binding = kWhittedBindingTexels) readonly buffer Texels { uint texels[]; };
layout(std430, binding = kWhittedBindingTextureRecords) readonly buffer Records { TextureRecord records[]; };
layout(std430, binding = kWhittedBindingTextureMaterials) readonly buffer TextureMaterials { RasterMaterial textureMaterials[]; };
layout(std430, binding = kWhittedBindingCornerUv) readonly buffer CornerUv { vec4 cornerUv[]; };
layout(std430, binding = kWhittedBindingEmitters) readonly buffer Emitters { EmitterRange emitters[]; };
layout(std430, binding = kWhittedBindingEmitterEntries) readonly buffer EmitterEntries { EmitterEntry emitterEntries[]; };
layout(std430, binding = kWhittedBindingTriangleEmitter) readonly buffer TriangleEmitter { uint triangleEmitter[]; };
layout(std430, binding = kWhittedBindingTriangleShading) readonly buffer TriangleShading { uint triangleShading[]; };
layout(std430, binding = kWhittedBindingShadingNormals) readonly buffer ShadingNormals { vec4 shadingNormals[]; };
layout(std430, binding = kWhittedBindingEmitterNodes) readonly buffer EmitterNodes { Box emitterNodes[]; };
layout(std430, binding = kWhittedBindingEmitterIndices) readonly buffer EmitterIndices { uint emitterIndices[]; };
layout(push_constant) uniform Push { WhittedPush pc; };

// +infinity (the CPU's kRayInfinity); 1e39 is beyond float range, so it rounds to +inf.
const float kInfinity = 1e39;

// The counters of this invocation's ray tree.
uvec4 work = uvec4(0u);      // rays, box tests, triangle tests, cells
uvec4 branches = uvec4(0u);  // reflection rays, transmission rays, TIR, cut by weight
uint cutByDepth = 0u;
uvec4 shadowWork = uvec4(0u);  // shadow rays, their triangle tests, their box tests, highlights
uvec2 directWork = uvec2(0u);  // --direct pixel: shadow and sky rays, their triangle tests

// What the BVH walk and triangle test (shared/bvh_trace.h) read and count.
vec3 corner(uint triangle, uint k) { return corners[3u * triangle + k].xyz; }
bool frontOnly(uint triangle) { return (triangles[triangle].y & kWhittedFrontOnly) != 0u; }
void bvhCountBox() { ++work.y; }
void bvhCountTriangle() { ++work.z; }

#ifdef LUZ_ACCEL_BVH
LUZ_BVH_CLOSEST_HIT(bvhClosestHit, nodes, indices)
Hit closestHit(PreparedRay ray) {
    if (params.counts.x == 0u) return Hit(ray.tMax, kVisibilityNone, 0.0, 0.0);
    return bvhClosestHit(ray);
}
#endif

#ifdef LUZ_ACCEL_NONE
Hit closestHit(PreparedRay ray) {
    Hit best = Hit(ray.tMax, kVisibilityNone, 0.0, 0.0);
    for (uint o = 0u; o < params.counts.x; ++o) {
        Box box = nodes[o];
        ++work.y;
        float tEnter;
        if (!raySlabTest(ray.origin, ray.invDir, ray.tMin, box.boxMin, box.boxMax, best.t, tEnter)) continue;
        for (uint i = box.a; i < box.a + box.b; ++i) updateClosest(ray, indices[i], best);
    }
    return best;
}
#endif

#ifdef LUZ_ACCEL_GRID
// Slab test that also returns the exit distance (raytrace/accel/grid.cpp's clipToBox).
bool clipToBox(PreparedRay ray, vec3 lo, vec3 hi, out float t0, out float t1) {
    t0 = ray.tMin;
    t1 = ray.tMax;
    for (int i = 0; i < 3; ++i) {
        float tNear = (lo[i] - ray.origin[i]) * ray.invDir[i];
        float tFar = (hi[i] - ray.origin[i]) * ray.invDir[i];
        if (tNear > tFar) {
            float swapped = tNear;
            tNear = tFar;
            tFar = swapped;
        }
        tFar *= 1.0 + 1e-6;
        t0 = max(t0, tNear);
        t1 = min(t1, tFar);
        if (t0 > t1) return false;
    }
    return true;
}

int cellCoordinate(float x, float lo, float invSize, uint resolution) {
    float c = floor((x - lo) * invSize);
    return c >= 0.0 ? int(min(c, float(resolution - 1u))) : 0;
}

Hit closestHit(PreparedRay ray) {
    Hit best = Hit(ray.tMax, kVisibilityNone, 0.0, 0.0);
    uvec3 res = params.gridResolution.xyz;
    if (res.x == 0u) return best;
    ++work.y;
    float t0, t1;
    if (!clipToBox(ray, params.gridBoundsMin.xyz, params.gridBoundsMax.xyz, t0, t1))
        return best;
    // The DDA state of Amanatides & Woo: current cell, next boundary per axis, spacing, step.
    precise vec3 p = ray.origin + t0 * ray.dir;
    ivec3 cell = ivec3(0), stepDir = ivec3(0), stop = ivec3(0);
    vec3 tNext = vec3(kInfinity), tDelta = vec3(kInfinity);
    for (int i = 0; i < 3; ++i) {
        float lo = params.gridBoundsMin[i], size = params.gridCellSize[i];
        cell[i] = cellCoordinate(p[i], lo, params.gridInvCellSize[i], res[i]);
        float d = ray.dir[i];
        if (d > 0.0) {
            stepDir[i] = 1;
            stop[i] = int(res[i]);
            tNext[i] = (lo + float(cell[i] + 1) * size - ray.origin[i]) / d;
            tDelta[i] = size / d;
        } else if (d < 0.0) {
            stepDir[i] = -1;
            stop[i] = -1;
            tNext[i] = (lo + float(cell[i]) * size - ray.origin[i]) / d;
            tDelta[i] = -size / d;
        }
    }
    uint mailbox[kWhittedMailboxSize];
    for (uint k = 0u; k < kWhittedMailboxSize; ++k) mailbox[k] = kVisibilityNone;
    uint next = 0u;
    for (;;) {
        ++work.w;
        uint index = uint(cell.x) + res.x * (uint(cell.y) + res.y * uint(cell.z));
        for (uint i = cellOffsets[index]; i < cellOffsets[index + 1u]; ++i) {
            uint t = indices[i];
            bool seen = false;
            for (uint k = 0u; k < kWhittedMailboxSize; ++k) seen = seen || mailbox[k] == t;
            if (seen) continue;
            mailbox[next++ & (kWhittedMailboxSize - 1u)] = t;
            updateClosest(ray, t, best);
        }
        // Done once the closest hit so far (or the ray's end) lies inside this cell.
        float exitT = min(tNext.x, min(tNext.y, tNext.z));
        if (best.t <= exitT || exitT > t1) break;
        int a = tNext.x < tNext.y ? (tNext.x < tNext.z ? 0 : 2) : (tNext.y < tNext.z ? 1 : 2);
        cell[a] += stepDir[a];
        if (cell[a] == stop[a]) break;
        tNext[a] += tDelta[a];
    }
    return best;
}
#endif

// ---- Highlights of punctual lights (the CPU's WhittedTracer::highlights, ShadowTester::visible).

bool shadowTriangleHit(PreparedRay ray, uint t) {
    ++shadowWork.y;
    float th, u, v;
    return rayTriangleWatertight(corner(t, 0u) - ray.origin, corner(t, 1u) - ray.origin, corner(t, 2u) - ray.origin,
                                 ray.axes, ray.shear, frontOnly(t), ray.tMin, ray.tMax, th, u, v);
}

// The light buffer's cell of a direction from the light (LightBuffer::cellOf).
uint lightCellOf(vec3 d, uint res) {
    vec3 a = abs(d);
    int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    int face = 2 * axis + (d[axis] < 0.0 ? 1 : 0);
    float w = a[axis];
    float x = d[(axis + 1) % 3] / w, y = d[(axis + 2) % 3] / w;
    float r = float(res);
    uint i = uint(clamp(floor((x + 1.0) * 0.5 * r), 0.0, r - 1.0));
    uint j = uint(clamp(floor((y + 1.0) * 0.5 * r), 0.0, r - 1.0));
    return uint(face) * res * res + j * res + i;
}

// Whether a triangle blocks the segment from origin to a point or spot light (LightBuffer::occluded):
// the cell's candidates nearest first, stopping at the first hit or at the first beyond the origin.
bool lightBufferOccluded(WhittedLight light, vec3 origin) {
    vec3 position = light.data.positionType.xyz;
    vec3 fromLight = origin - position;
    vec3 dir = position - origin;
    float len = length(dir);
    if (!(len > 0.0) || fromLight == vec3(0.0)) return false;
    uint cell = light.cells.x + lightCellOf(fromLight, light.cells.y);
    PreparedRay ray = prepareRay(origin, dir, 0.0, params.weights.z);
    float stop = len * (1.0 + 1e-4);
    for (uint k = lightCells[cell]; k < lightCells[cell + 1u]; ++k) {
        uvec2 entry = lightEntries[k];
        if (uintBitsToFloat(entry.y) > stop) break;
        if (shadowTriangleHit(ray, entry.x)) return true;
    }
    return false;
}

// Any hit along origin + t dir, t in (0, tMax] (Bvh::anyHit on the shadow BVH): towards a
// directional light or the sky (tMax infinity), or to a point on an emitter (kShadowRayEnd).
bool shadowBvhOccluded(vec3 origin, vec3 dir, float tMax) {
    if (params.counts.z == 0u) return false;
    PreparedRay ray = prepareRay(origin, dir, 0.0, tMax);
    uint stack[kWhittedBvhStackSize];
    uint sp = 0u;
    uint node = 0u;
    for (;;) {
        Box n = shadowNodes[node];
        ++shadowWork.z;
        float tEnter;
        if (raySlabTest(ray.origin, ray.invDir, ray.tMin, n.boxMin, n.boxMax, ray.tMax, tEnter)) {
            uint count = n.b >> 2u;
            if (count != 0u) {
                for (uint i = n.a; i < n.a + count; ++i)
                    if (shadowTriangleHit(ray, shadowIndices[i])) return true;
            } else {
                uint nearChild = node + 1u, farChild = n.a;
                if (ray.negative[n.b & 3u] != 0u) {
                    nearChild = n.a;
                    farChild = node + 1u;
                }
                stack[sp++] = farChild;
                node = nearChild;
                continue;
            }
        }
        if (sp == 0u) break;
        node = stack[--sp];
    }
    return false;
}

float maxChannel(vec3 v) { return max(v.x, max(v.y, v.z)); }

// Sum of the unshadowed lights' highlights at a specular hit, k_s f(l, v) E cos(theta_l) each
// (facing: unit geometric normal on the viewer's side, for the shadow rays' origin; shading: the
// normal the lobe is about; specular: k_r there). No ray where the unshadowed highlight is zero
// (below the surface, outside the cone), as on the CPU.
vec3 highlights(vec3 point, vec3 facing, vec3 shading, vec3 toViewer, vec3 specular, float exponent, float offsetScale) {
    vec3 origin = rayOffsetOrigin(point, facing, offsetScale);
    vec3 sum = vec3(0.0);
    uint lightCount = kHasLights ? params.counts.y : 0u;
    for (uint l = 0u; l < lightCount; ++l) {
        WhittedLight light = lights[l];
        LightSample ls = punctualLightSample(light.data, point);
        vec3 h = highlightRadiance(specular, shading, toViewer, ls, exponent);
        if (!(maxChannel(h) > 0.0)) continue;
        ++shadowWork.x;
        bool blocked = ls.distance < 0.0 ? shadowBvhOccluded(origin, ls.direction, kInfinity) : lightBufferOccluded(light, origin);
        if (blocked) continue;
        sum += h;
        ++shadowWork.w;
    }
    return sum;
}

#ifdef LUZ_DIRECT_PIXEL
// ---- --direct pixel: direct irradiance at a shading point (the CPU's PixelDirectLight::irradiance).

// The entry of an emitter whose CDF interval holds u, u rescaled within it (pickEmitterEntry).
uint pickEmitterEntry(EmitterRange range, inout float u) {
    uint lo = range.first, hi = range.first + range.count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (emitterEntries[mid].cdf > u) hi = mid;
        else lo = mid + 1u;
    }
    float below = lo > range.first ? emitterEntries[lo - 1u].cdf : 0.0;
    float width = emitterEntries[lo].cdf - below;
    u = width > 0.0 ? clamp((u - below) / width, 0.0, 0.99999994) : 0.0;
    return lo;
}

// The nearest emissive triangle along the ray, through the emitters' own BVH (Bvh::closestHit on
// emitterBvh, pixel_direct.cpp).
LUZ_BVH_CLOSEST_HIT(emitterClosestHit, emitterNodes, emitterIndices)

vec3 directIrradiance(vec3 point, vec3 normal, uint pixel, uint shadingPoint, float offsetScale) {
    // The counters of these rays go to directWork, not to the highlights' shadowWork.
    uvec4 savedShadow = shadowWork;
    vec3 origin = rayOffsetOrigin(point, normal, offsetScale);
    uint n = params.direct.y;
    // --spp: this sample's slot of its pixel's one set per emitter (and per cosine and sky set).
    uint slots = max(params.share.y, 1u), slot = params.share.x % slots;
    vec3 sum = vec3(0.0);
    uint emitterCount = kHasEmitters ? params.direct.z : 0u;
    uint m = emitterCount == 0u ? 0u : directBsdfSamples(n);
    // Every emitter's bound at this point first: how many samples each takes (direct_sampling.h).
    float total = 0.0;
    for (uint e = 0u; e < emitterCount; ++e) total += directEmitterBound(point, emitters[e]);
    uint sampleIndex = 0u;
    for (uint e = 0u; e < emitterCount; ++e) {
        EmitterRange range = emitters[e];
        uint rotation = directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
        uint ne = directEmitterSamples(n, directEmitterBound(point, range), total);
        for (uint j = 0u; j < ne; ++j) {
            uint f = directSharedIndex(j, slot, slots, rotation), s = sampleIndex + f;
            vec2 uv = directEmitterStratum(f, ne * slots, directRandom(pixel, shadingPoint, s, 0u),
                                           directRandom(pixel, shadingPoint, s, 1u));
            float u = uv.x;
            EmitterEntry entry = emitterEntries[pickEmitterEntry(range, u)];
            uint t = entry.triangle;
            vec3 p0 = corner(t, 0u), p1 = corner(t, 1u), p2 = corner(t, 2u);
            vec3 ny = normalize(cross(p1 - p0, p2 - p0));
            vec3 y = directTrianglePoint(p0, p1, p2, u, uv.y);
            vec3 term = directEmitterTerm(point, normal, y, ny, entry.radiance.rgb, range.area, ne, m);
            if (!(maxChannel(term) > 0.0)) continue;
            ++directWork.x;
            if (!shadowBvhOccluded(origin, rayOffsetOrigin(y, ny, offsetScale) - origin, params.weights.z)) sum += term;
        }
        sampleIndex += n * slots;
    }
    // The cosine rays (MIS with the area samples): the emitter each one hits first adds its share.
    // Closest hits through the pass's accelerator; their counters go to directWork too.
    uvec4 savedWork = work;
    uint cosineRotation = directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
    for (uint j = 0u; j < m; ++j) {
        uint f = directSharedIndex(j, slot, slots, cosineRotation), s = sampleIndex + f;
        vec2 uv = directSharedStratum(f, m, slots, directRandom(pixel, shadingPoint, s, 0u),
                                      directRandom(pixel, shadingPoint, s, 1u));
        vec3 dir = directCosineDirection(normal, uv.x, uv.y);
        ++directWork.x;
        // With few emitters, the nearest one through their own BVH and then a shadow ray to it, as
        // an area sample tests its point (the CPU's cosineRayEmission); else the pass's closest hit.
        bool emitterFirst = params.share.z != 0u;
        PreparedRay ray = prepareRay(origin, dir, 0.0, kInfinity);
        Hit hit = emitterFirst ? emitterClosestHit(ray) : closestHit(ray);
        if (hit.triangle == kVisibilityNone || triangleEmitter[hit.triangle] == kNoEmitter) continue;
        uint t = hit.triangle;
        vec3 p0 = corner(t, 0u), p1 = corner(t, 1u), p2 = corner(t, 2u);
        vec3 y = (1.0 - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
        vec3 ny = normalize(cross(p1 - p0, p2 - p0));
        EmitterRange range = emitters[triangleEmitter[t]];
        // Every entry of a range shares its material's L_e: the range's first entry holds it.
        vec3 radiance = emitterEntries[range.first].radiance.rgb;
        uint ne = directEmitterSamples(n, directEmitterBound(point, range), total);
        vec3 term = directEmitterTerm(point, normal, y, ny, radiance, range.area, ne, m);
        if (emitterFirst && (!(maxChannel(term) > 0.0) ||
                             shadowBvhOccluded(origin, rayOffsetOrigin(y, ny, offsetScale) - origin, params.weights.z)))
            continue;
        sum += term;
    }
    sampleIndex += m * slots;
    directWork.y += work.z - savedWork.z;
    work = savedWork;
    uint lightCount = kHasLights ? params.counts.y : 0u;
    for (uint l = 0u; l < lightCount; ++l) {  // punctual lights: exact, one ray each
        WhittedLight light = lights[l];
        LightSample ls = punctualLightSample(light.data, point);
        float cosTheta = dot(normal, ls.direction);
        if (!(cosTheta > 0.0) || ls.irradiance == vec3(0.0)) continue;
        ++directWork.x;
        bool blocked = ls.distance < 0.0 ? shadowBvhOccluded(origin, ls.direction, kInfinity) : lightBufferOccluded(light, origin);
        if (!blocked) sum += cosTheta * ls.irradiance;
    }
    if (kHasSky && params.sky.rgb != vec3(0.0)) {
        uint open = 0u;
        uint rotation = directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
        for (uint j = 0u; j < n; ++j) {
            uint f = directSharedIndex(j, slot, slots, rotation), s = sampleIndex + f;
            vec2 uv = directSharedStratum(f, n, slots, directRandom(pixel, shadingPoint, s, 0u),
                                          directRandom(pixel, shadingPoint, s, 1u));
            ++directWork.x;
            if (!shadowBvhOccluded(origin, directCosineDirection(normal, uv.x, uv.y), kInfinity)) ++open;
        }
        sum += params.sky.rgb * (kDirectPi * float(open) / float(n));
    }
    directWork.y += shadowWork.y - savedShadow.y;
    shadowWork = savedShadow;
    return sum;
}

#endif

vec3 sampleTexture(uint index, vec2 uv) {
    const TexelFootprint f = texelFootprint(records[index], uv);
    return blendTexels(f, unpackTexel(texels[f.index.x]), unpackTexel(texels[f.index.y]), unpackTexel(texels[f.index.z]),
                       unpackTexel(texels[f.index.w]));
}

// As TraceScene::localRadiance: textured triangles (alpha of the first corner above 0) show
// H / pi x texel reflectance + texel emission; directOverPi (--direct pixel's H / pi at the point)
// adds rho H / pi.
vec3 localRadiance(uint triangle, float u, float v, vec3 directOverPi) {
    const vec4 c0 = cornerRadiance[3u * triangle];
    const vec3 local = (1.0 - u - v) * c0.rgb + u * cornerRadiance[3u * triangle + 1u].rgb +
                       v * cornerRadiance[3u * triangle + 2u].rgb;
    if (!kHasTextures || !(c0.a > 0.0)) return local + materials[triangles[triangle].x].diffuse.rgb * directOverPi;
    const vec4 uv = (1.0 - u - v) * cornerUv[3u * triangle] + u * cornerUv[3u * triangle + 1u] +
                    v * cornerUv[3u * triangle + 2u];
    const RasterMaterial m = textureMaterials[uint(c0.a) - 1u];
    const vec3 base = m.textures.x != kNoTexture ? sampleTexture(m.textures.x, uv.xy) : vec3(1.0);
    const vec3 emissive = m.textures.y != kNoTexture ? sampleTexture(m.textures.y, uv.zw) : vec3(1.0);
    return texturedRadiance(m, base, emissive, local + directOverPi);
}

struct Job {
    vec3 origin;
    vec3 dir;
    vec3 weight;  // product of the k's above this ray
    uint depth;
};

// The ray tree below the first hit (firstTriangle at u, v, seen along primaryDir from the eye) of
// image pixel `pixel` (y * width + x: the direct light's random numbers).
vec3 traceTree(vec3 primaryDir, uint firstTriangle, float firstU, float firstV, uint pixel) {
    // The tree is linear in its leaves: the sum over every hit of (product of the k's on the way
    // down) x I_local there, so a stack of pending rays with their weights is enough.
    // The reflected child is walked next, so it stays in `next` instead of going through the
    // stack: the same order as pushing it last and popping it first (the CPU's), less stack traffic.
    Job stack[kWhittedStackSize];
    uint sp = 0u;
    Job next = Job(params.cameraPosition.xyz, primaryDir, vec3(1.0), 0u);
    bool pending = true;
    bool primary = true;
    uint maxDepth = params.image.z;
    float minWeight = params.weights.x;
    float offsetScale = params.weights.y;
    vec3 sum = vec3(0.0);
    uint shadingPoint = 0u;  // diffuse hits so far (the CPU's count, in the same walk order)
    for (;;) {
        Job job;
        if (pending) {
            job = next;
            pending = false;
        } else if (sp > 0u) {
            job = stack[--sp];
        } else {
            break;
        }
        Hit hit;
        if (primary) {
            hit = Hit(0.0, firstTriangle, firstU, firstV);  // from the visibility buffer: not cast
            primary = false;
        } else {
            ++work.x;
            hit = closestHit(prepareRay(job.origin, job.dir, 0.0, kInfinity));
        }
        if (hit.triangle == kVisibilityNone) {  // the ray leaves the scene: the sky (0 without one)
            sum += job.weight * params.sky.rgb;
            continue;
        }

        uint tri = hit.triangle;
        WhittedMaterial m = materials[triangles[tri].x];
        vec3 p0 = corner(tri, 0u), p1 = corner(tri, 1u), p2 = corner(tri, 2u);
        vec3 ng = cross(p1 - p0, p2 - p0);
        float ngLength = length(ng);
        if (!(ngLength > 0.0) || !rayFinite(ngLength)) continue;  // degenerate: no direction to shade
        vec3 normal = ng / ngLength;
        vec3 v = normalize(job.dir);
        bool front = dot(v, normal) < 0.0;
        float dielectricWeight = m.metalReflectance.a;
        bool dielectric = dielectricWeight > 0.0;
        // The back of a one-sided opaque surface has no patches: it neither emits nor reflects.
        if (!front && !dielectric) continue;
        if (front) {
            vec3 direct = vec3(0.0);
#ifdef LUZ_DIRECT_PIXEL
            // Diffuse: rho above zero, or textured (the first corner's alpha), as TraceScene::diffuse.
            if (params.direct.x != 0u &&
                (m.diffuse.rgb != vec3(0.0) || (kHasTextures && cornerRadiance[3u * tri].a > 0.0))) {
                // Nudged towards the centroid as on the CPU (a point on a seam lets rays slip out).
                float nu = hit.u + 1e-4 * (1.0 / 3.0 - hit.u), nv = hit.v + 1e-4 * (1.0 / 3.0 - hit.v);
                vec3 at = (1.0 - nu - nv) * p0 + nu * p1 + nv * p2;
                direct = directIrradiance(at, normal, pixel, shadingPoint++, offsetScale) * (1.0 / kDirectPi);
            }
#endif
            sum += job.weight * localRadiance(tri, hit.u, hit.v, direct);
        }
        if (m.flags.x == 0u) continue;
        if (job.depth >= maxDepth) {
            ++cutByDepth;
            continue;
        }

        // Shading frame facing the incoming ray; the hit point from barycentrics. Reflection,
        // refraction, Fresnel and highlights about the shading normal n (the CPU's, guarded alike).
        vec3 facing = front ? normal : -normal;
        vec3 point = (1.0 - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
        // Entering when the ray meets the front (outward) side: relative index 1/n, else n.
        float ior = m.transmissionTint.a;
        float etaI = front ? 1.0 : ior;
        float etaT = front ? ior : 1.0;
        float eta = etaI / etaT;
        vec3 shading = vec3(0.0);
        uint firstNormal = triangleShading[tri];
        if (firstNormal != kWhittedFlat)
            shading = rayInterpolatedNormal(shadingNormals[firstNormal].xyz, shadingNormals[firstNormal + 1u].xyz,
                                            shadingNormals[firstNormal + 2u].xyz, hit.u, hit.v);
        vec3 n = raySpecularNormal(v, facing, front ? shading : -shading, dielectric ? eta : 0.0);
        RaySpecularSplit split = raySpecularSplit(v, n, etaI, etaT, m.metalReflectance.rgb, dielectricWeight,
                                                  m.transmissionTint.rgb);
        if (split.totalInternal) ++branches.z;  // total internal reflection: all of it goes to reflection
        vec3 kr = split.kr, kt = split.kt, transmitted = split.transmitted;
        if (kHasLights && params.counts.y != 0u && maxChannel(job.weight * kr) >= minWeight)
            sum += job.weight * highlights(point, facing, n, -v, kr, m.highlight.x, offsetScale);
        // Children: transmission pushed first so reflection is walked first (as on the CPU).
        uint depth = job.depth + 1u;
        vec3 wt = job.weight * kt;
        if (maxChannel(kt) > 0.0) {
            if (maxChannel(wt) < minWeight) {
                ++branches.w;
            } else if (sp < kWhittedStackSize) {
                ++branches.y;
                stack[sp++] = Job(rayOffsetOrigin(point, -facing, offsetScale), transmitted, wt, depth);
            }
        }
        vec3 wr = job.weight * kr;
        if (maxChannel(kr) > 0.0) {
            if (maxChannel(wr) < minWeight) {
                ++branches.w;
            } else {
                ++branches.x;
                vec3 reflected = rayMirrorDirection(v, n);
                next = Job(rayOffsetOrigin(point, facing, offsetScale), reflected, wr, depth);
                pending = true;
            }
        }
    }
    return sum;
}

// The eye ray's direction through the pixel's sample point (params.subpixel), as the CPU's
// primaryRay computes it.
vec3 primaryDirection(uvec2 pixel) {
    float px = float(pixel.x) + params.subpixel.x, py = float(pixel.y) + params.subpixel.y;
    float tanHalf = params.cameraForward.w, aspect = params.cameraRight.w;
    precise float sx = (2.0 * px / float(params.image.x) - 1.0) * tanHalf * aspect;
    precise float sy = (1.0 - 2.0 * py / float(params.image.y)) * tanHalf;
    precise vec3 d = params.cameraForward.xyz + sx * params.cameraRight.xyz + sy * params.cameraUp.xyz;
    return normalize(d);
}

void main() {
    uint item = pc.firstItem + gl_GlobalInvocationID.x;
    if (gl_GlobalInvocationID.x >= pc.itemCount) return;
    uint index = pixels[item];
    if (index == kWhittedNoPixel) return;  // padding of a list made on the device (luz view)
    uint width = params.image.x;
    uvec2 pixel = uvec2(index % width, index / width);
    uvec4 seen = visibility[index];
    uint tri = seen.x;
    vec4 result = vec4(0.0);
    uint traced = 0u;
    // The host lists only specular pixels (every one with --direct pixel); the test is repeated so a
    // stale list cannot misread.
    if (tri != kVisibilityNone && tri < params.image.w && (params.direct.x != 0u || materials[triangles[tri].x].flags.x != 0u)) {
        result = vec4(traceTree(primaryDirection(pixel), tri, uintBitsToFloat(seen.y), uintBitsToFloat(seen.z),
                                    params.direct.w + index), 1.0);
        traced = 1u;
    }
    // Results per listed pixel, not per image pixel: the host reads back only the traced ones.
    outRadiance[item] = result;
    if (params.counts.w == 0u) outCounters[item] = WhittedPixelCounters(work, branches, uvec4(cutByDepth, traced, directWork), shadowWork);
}
