// Punctual lights (glTF KHR_lights_punctual) and their specular highlight, shared by the CPU passes
// and the GPU tracer so both evaluate every light with the very same code.
//
// Units (CONVENTIONS.md): `intensity` = color * intensity is radiant intensity I per steradian for
// point and spot lights, irradiance on a surface facing the light for directional lights.
// Falloff as the extension's README recommends ("Range Property", "Inner and Outer Cone Angles"):
//   distance:  E = I / d^2 * clamp(1 - (d / range)^4, 0, 1)        (range 0: no window)
//   spot cone: s = clamp((cos(a) - cos(outer)) / (cos(inner) - cos(outer)), 0, 1)^2
//
// Highlight: a normalised Blinn-Phong lobe (Blinn 1977, "Models of Light Reflection for Computer
// Synthesized Pictures") used as a microfacet distribution, normalised over solid angle,
//     D(h) = (n + 1) / (2 pi) (N.H)^n,         integral of D over the hemisphere of h = 1,
// in the microfacet BRDF with Neumann et al.'s shadowing term ("Compact Metallic Reflectance
// Models", Eurographics 1999: G / (N.L N.V) = 1 / max(N.L, N.V)) and the half-vector Jacobian
// 1 / (4 L.H) (Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces"):
//     f(l, v) = k_s D(h) / (4 (L.H) max(N.L, N.V)),   H = normalize(l + v).
// Its directional albedo is integral D(h) N.L / max(N.L, N.V) dh <= integral D(h) dh = 1 times
// k_s for every v, so a highlight never creates energy, and it tends to k_s (a mirror) as n grows.
// The exponent comes from the glTF roughness r through alpha = r^2 as the Beckmann-equivalent
// exponent n = 2 / alpha^2 - 2 (Walter et al. 2007, section 5.2), with alpha clamped to
// kHighlightMinAlpha so a perfect mirror (r = 0), which would reflect a point light as a point,
// gives a small finite highlight: n <= 4998, a lobe about sqrt(2 / n) = 0.02 rad wide in H. At the
// mirror configuration (H = N, theta the angle of incidence) the highlight radiance is
// k_s (n + 1) / (8 pi cos theta) I / d^2. k_s is the hit's specular coefficient, the caller's k_r:
// metalReflectance for metals, dielectricWeight x Fresnel(cos theta_view) for dielectrics.
#ifndef LUZ_SHARED_PUNCTUAL_H
#define LUZ_SHARED_PUNCTUAL_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace luz::shared {
using glm::clamp;
using glm::length;
using glm::max;
using glm::min;
using std::exp;
using std::log;
using std::sqrt;
}  // namespace luz::shared
#endif

LUZ_NAMESPACE_BEGIN

const float kPunctualPi = 3.14159265358979323846f;
const float kLightPoint = 0.0f;  // PunctualLightData::positionType.w
const float kLightSpot = 1.0f;
const float kLightDirectional = 2.0f;
const float kHighlightMinAlpha = 0.02f;

// One light as the GPU reads it (std430: four vec4, 64 bytes), made on the CPU by
// punctualLightData() (raytrace/light/punctual_lights.h).
struct PunctualLightData {
    vec4 positionType;    // xyz: world position, metres (point, spot); w: kLightPoint/Spot/Directional
    vec4 directionRange;  // xyz: unit direction the light shines along (spot, directional); w: range, 0 = none
    vec4 intensity;       // rgb: I (point, spot) or irradiance (directional); w unused
    vec4 cone;            // x: cos(outer cone), y: 1 / max(1e-3, cos(inner) - cos(outer)); zw unused
};

// What a light sends to one point, before the receiver's cosine and before shadowing.
struct LightSample {
    vec3 direction;   // unit, from the point towards the light
    float distance;   // to the light, metres; < 0 for a directional light (shadow ray to infinity)
    vec3 irradiance;  // on a surface at the point facing the light
};

// The extension's smooth cone falloff; cosAngle: between the spot axis and the light-to-point ray.
LUZ_FN float punctualSpotFactor(float cosAngle, float cosOuter, float inverseCosRange) {
    float s = clamp((cosAngle - cosOuter) * inverseCosRange, 0.0f, 1.0f);
    return s * s;
}

// The extension's range window (multiplies 1 / d^2); range <= 0: no window.
LUZ_FN float punctualRangeWindow(float distance, float range) {
    if (range <= 0.0f) return 1.0f;
    float q = distance / range;
    q = q * q;
    return clamp(1.0f - q * q, 0.0f, 1.0f);
}

LUZ_FN LightSample punctualLightSample(PunctualLightData light, vec3 point) {
    LightSample s;
    if (light.positionType.w == kLightDirectional) {
        s.direction = -vec3(light.directionRange);
        s.distance = -1.0f;
        s.irradiance = vec3(light.intensity);
        return s;
    }
    vec3 toLight = vec3(light.positionType) - point;
    float d = length(toLight);
    s.distance = d;
    s.direction = d > 0.0f ? toLight / d : vec3(0.0f, 0.0f, 1.0f);
    float falloff = d > 0.0f ? punctualRangeWindow(d, light.directionRange.w) / (d * d) : 0.0f;
    if (light.positionType.w == kLightSpot)
        falloff *= punctualSpotFactor(dot(-s.direction, vec3(light.directionRange)), light.cone.x, light.cone.y);
    s.irradiance = vec3(light.intensity) * falloff;
    return s;
}

// Blinn-Phong exponent of a glTF roughness (see the header comment).
LUZ_FN float highlightExponent(float roughness) {
    float alpha = max(roughness * roughness, kHighlightMinAlpha);
    return 2.0f / (alpha * alpha) - 2.0f;
}

// log(1 - x) for 0 <= x <= 1 with a small relative error for small x (GLSL has no log1p): the
// series -(x + x^2/2 + ... + x^7/7) below 1/32 (truncation below 4e-12 relative), log(1 - x) above.
LUZ_FN float highlightLogOneMinus(float x) {
    if (x < 0.03125f) {
        LUZ_PRECISE float s = 1.0f / 7.0f;
        s = 1.0f / 6.0f + x * s;
        s = 1.0f / 5.0f + x * s;
        s = 1.0f / 4.0f + x * s;
        s = 1.0f / 3.0f + x * s;
        s = 1.0f / 2.0f + x * s;
        s = 1.0f + x * s;
        return -x * s;
    }
    return log(1.0f - x);
}

// (N.H)^n for a unit normal and an unnormalised half vector h of length hLength, as
// exp(n log(1 - x)) with x = 1 - N.H = sin^2 / (1 + cos) and sin^2 = |N x h|^2 / |h|^2. Why not
// pow(N.H, n): near the peak N.H rounds to within an ulp (6e-8) of 1, so at n = 4998 one rounding of
// the cosine moves the highlight by 3e-4 of itself, and the CPU and GPU tracers (whose directions
// differ by an ulp after a bounce) would disagree by that much; the cross product keeps x to about
// 1e-5 of itself, so the two agree to about that.
LUZ_FN float highlightPowerOfCos(vec3 normal, vec3 h, float hLength, float exponent) {
    float cosH = dot(normal, h) / hLength;
    if (!(cosH > 0.0f)) return 0.0f;
    vec3 c = cross(normal, h);
    float sin2 = min(dot(c, c) / (hLength * hLength), 1.0f);
    float x = sin2 / (1.0f + cosH);
    // Below e^-80 (1.8e-35) of its peak the lobe is negligible: 0, so no shadow ray is cast for it,
    // and no result lands among the denormals, which the GPU flushes to zero and the CPU keeps.
    float y = exponent * highlightLogOneMinus(x);
    return y > -80.0f ? exp(y) : 0.0f;
}

// The highlight BRDF without k_s, f(l, v) / k_s = D(h) / (4 (L.H) max(N.L, N.V)), per steradian.
// normal: unit, on the side of the viewer; toViewer, toLight: unit. 0 when either lies below.
LUZ_FN float highlightBrdf(vec3 normal, vec3 toViewer, vec3 toLight, float exponent) {
    float cosV = dot(normal, toViewer);
    float cosL = dot(normal, toLight);
    if (cosV <= 0.0f || cosL <= 0.0f) return 0.0f;
    vec3 h = toViewer + toLight;
    float hLength = length(h);
    if (!(hLength > 0.0f)) return 0.0f;
    float cosLH = max(dot(toLight, h) / hLength, 1e-6f);
    float distribution = (exponent + 1.0f) / (2.0f * kPunctualPi) * highlightPowerOfCos(normal, h, hLength, exponent);
    return distribution / (4.0f * cosLH * max(cosL, cosV));
}

// Radiance a highlight adds towards the viewer, k_s f(l, v) E cos(theta_l), for an unshadowed
// light; specular: k_s per channel.
LUZ_FN vec3 highlightRadiance(vec3 specular, vec3 normal, vec3 toViewer, LightSample light, float exponent) {
    float cosL = dot(normal, light.direction);
    if (cosL <= 0.0f) return vec3(0.0f);
    return specular * (highlightBrdf(normal, toViewer, light.direction, exponent) * cosL) * light.irradiance;
}

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::PunctualLightData) == 64, "PunctualLightData is a std430 layout");
#endif

#endif
