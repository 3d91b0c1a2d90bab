// The hemicube of Cohen & Greenberg, "The Hemi-Cube: A Radiosity Solution for Complex
// Environments" (SIGGRAPH 1985): shared by the CPU reference and the GPU rasterizer so both place,
// rotate and weight the hemicube identically.
//
// Frame of a hemicube: x = tangent, y = bitangent, z = patch normal; the eye sits at the patch
// centre, just off the surface. The top face is the plane z = 1 with x, y in [-1, 1]
// (N x N cells); each side face is at distance 1 with u in [-1, 1] across and height z in [0, 1]
// (N x N/2 cells). Delta form factors: top dA / (pi (x^2 + y^2 + 1)^2),
// side z dA / (pi (u^2 + z^2 + 1)^2), dA = (2/N)^2.
#ifndef LUZ_SHARED_HEMICUBE_H
#define LUZ_SHARED_HEMICUBE_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

const uint kHemicubeFaces = 5u;
const uint kHemicubeTopFace = 0u;
const float kPi = 3.14159265358979323846f;

// Cells of one face: top N x N, sides N x N/2.
LUZ_FN uvec2 hemicubeFaceCells(uint face, uint resolution) {
    return face == kHemicubeTopFace ? uvec2(resolution, resolution)
                                    : uvec2(resolution, resolution / 2u);
}

// Centre of cell (i, j) in face coordinates: (x, y) on the top face in [-1, 1]^2, (u, z) on a side
// face with u in [-1, 1] and z in [0, 1].
LUZ_FN vec2 hemicubeCellCentre(uint face, uint i, uint j, uint resolution) {
    float cell = 2.0f / float(resolution);
    float a = -1.0f + (float(i) + 0.5f) * cell;
    float b = (face == kHemicubeTopFace ? -1.0f : 0.0f) + (float(j) + 0.5f) * cell;
    return vec2(a, b);
}

// Unnormalised delta form factor of a cell whose centre is at face coordinates c.
LUZ_FN float hemicubeDeltaFormFactor(uint face, vec2 c, uint resolution) {
    float cell = 2.0f / float(resolution);
    float dA = cell * cell;
    float d = c.x * c.x + c.y * c.y + 1.0f;
    float w = face == kHemicubeTopFace ? 1.0f : c.y;  // the side faces' cosine at the patch
    return w * dA / (kPi * d * d);
}

// Face axes in the hemicube frame: right (increasing first face coordinate), up (second), and the
// viewing direction. Face 0 looks along the normal; faces 1..4 along +x, -x, +y, -y.
LUZ_FN vec3 hemicubeFaceRight(uint face) {
    if (face == 0u) return vec3(1.0f, 0.0f, 0.0f);
    if (face == 1u) return vec3(0.0f, 1.0f, 0.0f);
    if (face == 2u) return vec3(0.0f, -1.0f, 0.0f);
    if (face == 3u) return vec3(-1.0f, 0.0f, 0.0f);
    return vec3(1.0f, 0.0f, 0.0f);
}
LUZ_FN vec3 hemicubeFaceUp(uint face) {
    return face == 0u ? vec3(0.0f, 1.0f, 0.0f) : vec3(0.0f, 0.0f, 1.0f);
}
LUZ_FN vec3 hemicubeFaceForward(uint face) {
    if (face == 0u) return vec3(0.0f, 0.0f, 1.0f);
    if (face == 1u) return vec3(1.0f, 0.0f, 0.0f);
    if (face == 2u) return vec3(-1.0f, 0.0f, 0.0f);
    if (face == 3u) return vec3(0.0f, 1.0f, 0.0f);
    return vec3(0.0f, -1.0f, 0.0f);
}

// A well-mixed 32-bit hash (Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020, pcg).
LUZ_FN uint hemicubeHash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Rotation of patch p's hemicube about its normal, in radians: varied per patch so the cell grid
// does not alias the same way on neighbouring patches (Cohen & Greenberg 1985, section 5).
LUZ_FN float hemicubeRotation(uint patchIndex) {
    return float(hemicubeHash(patchIndex) >> 8u) * (2.0f * kPi / 16777216.0f);
}

// Tangent of a unit normal, branchless and continuous except at one point (Duff et al.,
// "Building an Orthonormal Basis, Revisited", JCGT 2017), then rotated by angle about n.
LUZ_FN vec3 hemicubeTangent(vec3 n, float angle) {
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0f + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    return cos(angle) * t + sin(angle) * bt;
}

LUZ_NAMESPACE_END

#endif
