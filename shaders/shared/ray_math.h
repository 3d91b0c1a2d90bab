// Ray arithmetic shared by the CPU tracer (app/raytrace/accel/ray.cpp) and the GPU tracer
// (shaders/whitted.comp), so the two cannot drift: the watertight ray-triangle test of Woop, Benthin
// & Wald 2013 ("Watertight Ray/Triangle Intersection", JCGT 2(1)), the slab test widened by PBRT's
// 2 gamma(3), the robust origin offsets of Wachter & Binder ("A Fast and Robust Method for Avoiding
// Self-Intersection", Ray Tracing Gems ch. 6), and the exact unpolarised Fresnel reflectance.
// The edge fallback and Fresnel use double precision (the GPU needs shaderFloat64).
#ifndef LUZ_SHARED_RAY_MATH_H
#define LUZ_SHARED_RAY_MATH_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// gamma(3) = 3 eps / (1 - 3 eps) for float (PBRT's bound on three roundings).
const float kRayGamma3 = 3.0f * 5.9604645e-8f / (1.0f - 3.0f * 5.9604645e-8f);

// Finite test on the bits (safe from fast-math assumptions about NaN).
LUZ_FN bool rayFinite(float x) { return (floatBitsToUint(x) & 0x7f800000u) != 0x7f800000u; }

// 1 / d, with +-1e30 standing in for 1 / 0 (no NaN in slab tests); the sign follows d's sign bit.
LUZ_FN float raySafeInverse(float d) {
    if (abs(d) > 1e-30f) return 1.0f / d;
    return (floatBitsToUint(d) >> 31u) != 0u ? -1e30f : 1e30f;
}

// The shear of the watertight test: kz is the dominant axis of dir, (kx, ky) keep the winding;
// shear = (dir[kx] / dir[kz], dir[ky] / dir[kz], 1 / dir[kz]).
LUZ_FN void rayShear(vec3 dir, LUZ_OUT(ivec3) axes, LUZ_OUT(vec3) shear) {
    vec3 a = abs(dir);
    int kz = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    int kx = (kz + 1) % 3;
    int ky = (kx + 1) % 3;
    if (dir[kz] < 0.0f) {  // keeps the winding (sign of det) meaningful
        int swapped = kx;
        kx = ky;
        ky = swapped;
    }
    axes = ivec3(kx, ky, kz);
    shear = vec3(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0f / dir[kz]);
}

// Watertight ray-triangle test. a, b, c: the corners minus the ray origin. On a hit with
// tMin < t <= tMaxInclusive writes t and the barycentrics u, v of corners 1 and 2. frontOnly: a hit
// on the back (clockwise) side does not count.
LUZ_FN bool rayTriangleWatertight(vec3 a, vec3 b, vec3 c, ivec3 axes, vec3 shear, bool frontOnly, float tMin,
                                  float tMaxInclusive, LUZ_OUT(float) t, LUZ_OUT(float) u, LUZ_OUT(float) v) {
    int kx = axes.x, ky = axes.y, kz = axes.z;
    // Shear and scale so the ray runs along +z from the origin (2D problem in x, y).
    LUZ_PRECISE float ax = a[kx] - shear.x * a[kz];
    LUZ_PRECISE float ay = a[ky] - shear.y * a[kz];
    LUZ_PRECISE float bx = b[kx] - shear.x * b[kz];
    LUZ_PRECISE float by = b[ky] - shear.y * b[kz];
    LUZ_PRECISE float cx = c[kx] - shear.x * c[kz];
    LUZ_PRECISE float cy = c[ky] - shear.y * c[kz];
    // Scaled barycentrics: edge functions of the edges opposite corners 0, 1, 2.
    LUZ_PRECISE float e0 = cx * by - cy * bx;
    LUZ_PRECISE float e1 = ax * cy - ay * cx;
    LUZ_PRECISE float e2 = bx * ay - by * ax;
    if (e0 == 0.0f || e1 == 0.0f || e2 == 0.0f) {
        // On an edge in float: decide in double so neighbours sharing the edge agree (the paper's
        // fallback; the products of floats are exact in double).
        e0 = float(double(cx) * double(by) - double(cy) * double(bx));
        e1 = float(double(ax) * double(cy) - double(ay) * double(cx));
        e2 = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    // det > 0: the ray sees the front (counter-clockwise) side.
    if (frontOnly) {
        if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) return false;
    } else if ((e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) && (e0 > 0.0f || e1 > 0.0f || e2 > 0.0f)) {
        return false;
    }
    LUZ_PRECISE float det = e0 + e1 + e2;
    if (det == 0.0f || !rayFinite(det)) return false;
    LUZ_PRECISE float az = shear.z * a[kz];
    LUZ_PRECISE float bz = shear.z * b[kz];
    LUZ_PRECISE float cz = shear.z * c[kz];
    LUZ_PRECISE float tScaled = e0 * az + e1 * bz + e2 * cz;
    float inv = 1.0f / det;
    float tHit = tScaled * inv;
    if (!(tHit > tMin && tHit <= tMaxInclusive)) return false;
    t = tHit;
    u = e1 * inv;
    v = e2 * inv;
    return true;
}

// Slab test of the ray (origin, invDir) over (tMin, tMaxInclusive] against [boxMin, boxMax]; writes
// the entry distance. The far distance is widened by 2 gamma(3) so rounding never drops a box a
// triangle touches.
LUZ_FN bool raySlabTest(vec3 origin, vec3 invDir, float tMin, vec3 boxMin, vec3 boxMax, float tMaxInclusive,
                        LUZ_OUT(float) tEnter) {
    float t0 = tMin, t1 = tMaxInclusive;
    for (int i = 0; i < 3; ++i) {
        float tNear = (boxMin[i] - origin[i]) * invDir[i];
        float tFar = (boxMax[i] - origin[i]) * invDir[i];
        if (tNear > tFar) {
            float swapped = tNear;
            tNear = tFar;
            tFar = swapped;
        }
        tFar *= 1.0f + 2.0f * kRayGamma3;
        t0 = tNear > t0 ? tNear : t0;
        t1 = tFar < t1 ? tFar : t1;
        if (t0 > t1) return false;
    }
    tEnter = t0;
    return true;
}

// Wachter & Binder's offset: moves p off its surface to the side n points to, by an integer number
// of ulps (256 |n_i|) per coordinate, or by scale / 65536 |n_i| for coordinates near zero
// (|p_i| < scale / 32), so it scales with the magnitude of the position. n: unit geometric normal
// on the wanted side; scale: the scene's size (offsetScale in raytrace/accel/ray.h; 1 for metre scenes).
LUZ_FN vec3 rayOffsetOrigin(vec3 p, vec3 n, float scale) {
    vec3 result = p;
    for (int i = 0; i < 3; ++i) {
        if (abs(p[i]) < scale / 32.0f) {  // near zero ulps are tiny: a fixed step instead
            result[i] = p[i] + (scale / 65536.0f) * n[i];
        } else {
            // Moving the bit pattern away from (towards) zero grows (shrinks) |p_i| by whole ulps.
            int ulps = int(256.0f * n[i]);
            uint step = uint(p[i] < 0.0f ? -ulps : ulps);
            result[i] = uintBitsToFloat(floatBitsToUint(p[i]) + step);
        }
    }
    return result;
}

// Exact unpolarised Fresnel reflectance of a dielectric boundary (etaI, etaT > 0, finite), light
// arriving at cosine cosI from the side of index etaI; 1 under total internal reflection.
LUZ_FN float fresnelDielectricExact(float cosI, float etaI, float etaT) {
    double c = clamp(double(cosI), -1.0, 1.0);
    double ni = double(etaI), nt = double(etaT);
    if (c < 0.0) {  // arriving from the other side: the media swap roles
        double swapped = ni;
        ni = nt;
        nt = swapped;
        c = -c;
    }
    double sinI = sqrt(max(0.0, 1.0 - c * c));
    double sinT = ni / nt * sinI;
    if (sinT >= 1.0) return 1.0f;  // total internal reflection
    double cosT = sqrt(max(0.0, 1.0 - sinT * sinT));
    double sDen = ni * c + nt * cosT;
    double pDen = nt * c + ni * cosT;
    if (sDen <= 0.0 || pDen <= 0.0) return 1.0f;
    double rs = (ni * c - nt * cosT) / sDen;
    double rp = (nt * c - ni * cosT) / pDen;
    return float(0.5 * (rs * rs + rp * rp));
}

// ---- Shading normals at specular hits (glTF NORMAL interpolated over the triangle, Phong 1975).

// The shading normal at barycentrics (u, v) of corners 1 and 2 from the corners' unit normals,
// renormalised; (0, 0, 0) where they cancel (no direction to use: the caller keeps the flat one).
LUZ_FN vec3 rayInterpolatedNormal(vec3 n0, vec3 n1, vec3 n2, float u, float v) {
    vec3 n = (1.0f - u - v) * n0 + u * n1 + v * n2;
    float length2 = dot(n, n);
    if (!(length2 > 1e-12f) || !rayFinite(length2)) return vec3(0.0f);
    return n / sqrt(length2);
}

// The mirror direction of unit v about unit n, R = V - 2 (V.N) N (renormalised against rounding).
LUZ_FN vec3 rayMirrorDirection(vec3 v, vec3 n) { return normalize(v - 2.0f * dot(v, n) * n); }

// The normal a specular hit reflects, refracts and weighs Fresnel about. v: unit incoming
// direction; facing: the unit geometric normal on v's side (dot(v, facing) <= 0); shading: the
// unit shading normal turned to the same side of the triangle (its front or back as facing is), or
// (0, 0, 0) for none; eta: the relative index etaI / etaT of a dielectric, 0 for a metal.
// Interpolated normals are not the surface's: about them the mirror ray can point below the
// geometric surface, or the refracted one above it, near the silhouette of a coarse mesh (Veach
// 1997, thesis section 5.3, on shading normals). luz then uses the geometric normal for the whole
// hit (reflection, refraction and Fresnel alike, so k_r + k_t stays one Fresnel split) rather
// than bending the ray to the surface: the flat facet's answer, never a ray through the surface.
// Also where the shading normal leans away from the facet (dot <= 0) or the viewer sees its back.
LUZ_FN vec3 raySpecularNormal(vec3 v, vec3 facing, vec3 shading, float eta) {
    if (!(dot(shading, facing) > 0.0f)) return facing;
    float cosI = -dot(v, shading);
    if (!(cosI > 0.0f)) return facing;
    cosI = min(cosI, 1.0f);
    if (!(dot(rayMirrorDirection(v, shading), facing) > 0.0f)) return facing;
    if (eta > 0.0f) {
        float k = 1.0f - eta * eta * (1.0f - cosI * cosI);
        if (k > 0.0f && !(dot(normalize(eta * v + (eta * cosI - sqrt(k)) * shading), facing) < 0.0f)) return facing;
    }
    return shading;
}

// An ideal specular hit's split (Whitted 1980): a metal reflects k_r = metal; a dielectric of weight
// w reflects w F and transmits k_t = w (1 - F) tint along Snell's direction, F its exact Fresnel
// reflectance (fresnelDielectricExact), all of w reflected under total internal reflection. v: unit
// incoming; n: the unit normal split about (raySpecularNormal's), on v's side; etaI, etaT: the
// indices on v's side and beyond. The ray pass and the extended form factors split alike.
struct RaySpecularSplit {
    vec3 kr;
    vec3 kt;           // (0, 0, 0): nothing transmitted
    vec3 transmitted;  // unit where kt is not zero
    bool totalInternal;
};
LUZ_FN RaySpecularSplit raySpecularSplit(vec3 v, vec3 n, float etaI, float etaT, vec3 metal, float dielectricWeight,
                                         vec3 tint) {
    RaySpecularSplit s;
    s.kr = metal;
    s.kt = vec3(0.0f);
    s.transmitted = vec3(0.0f);
    s.totalInternal = false;
    if (dielectricWeight > 0.0f) {
        float cosI = min(-dot(v, n), 1.0f);
        float eta = etaI / etaT;
        float k = 1.0f - eta * eta * (1.0f - cosI * cosI);
        float fresnel = 1.0f;
        if (k > 0.0f) fresnel = fresnelDielectricExact(cosI, etaI, etaT);
        if (fresnel >= 1.0f) {
            s.totalInternal = true;
            fresnel = 1.0f;
        } else {
            s.transmitted = normalize(eta * v + (eta * cosI - sqrt(k)) * n);  // Snell
            s.kt = dielectricWeight * (1.0f - fresnel) * tint;
        }
        s.kr += vec3(dielectricWeight * fresnel);
    }
    return s;
}

LUZ_NAMESPACE_END

#endif
