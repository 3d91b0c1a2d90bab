// GLSL only: the receiver factor F_ji of a shot (radiosity/solve/shooting/shooting.cpp's rule, Baum, Rushmeier &
// Winget 1989), for progressive_distribute.comp (patches) and progressive_element_distribute.comp
// (patches over elements). The includer declares `PolygonGpu polygons[]`, every polygon the
// shooter's and the receiver's PatchGpu::polygons index.
#ifndef LUZ_SHARED_RECEIVER_FACTOR_H
#define LUZ_SHARED_RECEIVER_FACTOR_H

// Differential area at p (normal n) to polygon s, clipped to the half-space in front; its far
// field where s is small against its distance and wholly in front (shooting.cpp's pointToPolygon
// says why and how close: kFarPolygonRatio).
float pointToPolygon(vec3 p, vec3 n, PolygonGpu s) {
    uint m = uint(s.corners[0].w);
    // The area centroid (of a quad's two triangles), as shooting.cpp.
    vec3 t0 = cross(s.corners[1].xyz - s.corners[0].xyz, s.corners[2].xyz - s.corners[0].xyz);
    vec3 t1 = m == 4u ? cross(s.corners[2].xyz - s.corners[0].xyz, s.corners[3].xyz - s.corners[0].xyz) : vec3(0.0);
    float a0 = length(t0), a1 = length(t1);
    vec3 c0 = (s.corners[0].xyz + s.corners[1].xyz + s.corners[2].xyz) / 3.0;
    vec3 c1 = m == 4u ? (s.corners[0].xyz + s.corners[2].xyz + s.corners[3].xyz) / 3.0 : c0;
    vec3 mean = a0 + a1 > 0.0 ? (a0 * c0 + a1 * c1) / (a0 + a1) : c0;
    vec3 d = mean - p;
    float d2 = dot(d, d);
    float radius2 = 0.0;
    bool inFront = true;
    for (uint k = 0u; k < m; ++k) {
        vec3 e = s.corners[k].xyz - mean;
        radius2 = max(radius2, dot(e, e));
        inFront = inFront && dot(s.corners[k].xyz - p, n) > 0.0;
    }
    if (a0 + a1 > 0.0 && inFront && radius2 * kFarPolygonRatio * kFarPolygonRatio < d2)
        return dot(n, d) * abs(dot(0.5 * (t0 + t1), d)) / (3.14159265358979 * d2 * d2);
    vec3 clipped[8];
    uint count = 0u;
    for (uint k = 0u; k < m; ++k) {
        vec3 a = s.corners[k].xyz - p;
        vec3 b = s.corners[(k + 1u) % m].xyz - p;
        float da = dot(a, n), db = dot(b, n);
        if (da > 0.0) clipped[count++] = a;
        if ((da > 0.0) != (db > 0.0)) clipped[count++] = a + (b - a) * (da / (da - db));
    }
    if (count < 3u) return 0.0;
    float sum = 0.0;
    for (uint k = 0u; k < count; ++k) {
        vec3 a = clipped[k], b = clipped[(k + 1u) % count];
        vec3 c = cross(a, b);
        float cl = length(c);
        if (cl > 0.0) sum += atan(cl, dot(a, b)) * dot(n, c) / cl;
    }
    return abs(sum) / (2.0 * 3.14159265358979);
}

// The same to every polygon of a patch (a group's polygons do not overlap: their factors add).
float pointToPatch(vec3 p, vec3 n, PatchGpu s) {
    float sum = 0.0;
    for (uint k = 0u; k < s.polygons.y; ++k) sum += pointToPolygon(p, n, polygons[s.polygons.x + k]);
    return sum;
}

// The closed form from the receiver to the shooter averaged over the receiver: at its centre when
// it is small against the distance, else over four points of each of its polygons (the centres of
// the midpoint sub-quads or sub-triangles), area-weighted, as shooting.cpp's receiverToPatch.
float receiverToPatch(PatchGpu receiver, PatchGpu shooter) {
    vec3 d = receiver.centreArea.xyz - shooter.centreArea.xyz;
    if (receiver.centreArea.w * kNearReceiverRatio * kNearReceiverRatio < dot(d, d))
        return pointToPatch(receiver.centreArea.xyz, receiver.normal.xyz, shooter);
    float sum = 0.0, area = 0.0;
    for (uint k = 0u; k < receiver.polygons.y; ++k) {
        PolygonGpu p = polygons[receiver.polygons.x + k];
        vec3 c0 = p.corners[0].xyz, c1 = p.corners[1].xyz, c2 = p.corners[2].xyz, c3 = p.corners[3].xyz;
        bool quad = uint(p.corners[0].w) == 4u;
        float a = 0.5 * length(cross(c1 - c0, c2 - c0)) + (quad ? 0.5 * length(cross(c2 - c0, c3 - c0)) : 0.0);
        vec3 q[4];
        if (quad) {
            q[0] = 0.5625 * c0 + 0.1875 * c1 + 0.0625 * c2 + 0.1875 * c3;  // bilinear (0.25, 0.25)
            q[1] = 0.1875 * c0 + 0.5625 * c1 + 0.1875 * c2 + 0.0625 * c3;  // (0.75, 0.25)
            q[2] = 0.0625 * c0 + 0.1875 * c1 + 0.5625 * c2 + 0.1875 * c3;  // (0.75, 0.75)
            q[3] = 0.1875 * c0 + 0.0625 * c1 + 0.1875 * c2 + 0.5625 * c3;  // (0.25, 0.75)
        } else {
            vec3 m01 = 0.5 * (c0 + c1), m12 = 0.5 * (c1 + c2), m20 = 0.5 * (c2 + c0);
            q[0] = (c0 + m01 + m20) / 3.0;
            q[1] = (c1 + m12 + m01) / 3.0;
            q[2] = (c2 + m20 + m12) / 3.0;
            q[3] = (m01 + m12 + m20) / 3.0;
        }
        area += a;
        // A polygon small against its distance from the shooter: its centre (shooting.cpp).
        vec3 mid = 0.25 * (q[0] + q[1] + q[2] + q[3]);
        vec3 dm = mid - shooter.centreArea.xyz;
        if (a * kNearReceiverRatio * kNearReceiverRatio < dot(dm, dm)) {
            sum += a * pointToPatch(mid, receiver.normal.xyz, shooter);
            continue;
        }
        for (uint m = 0u; m < 4u; ++m) sum += 0.25 * a * pointToPatch(q[m], receiver.normal.xyz, shooter);
    }
    return area > 0.0 ? sum / area : pointToPatch(receiver.centreArea.xyz, receiver.normal.xyz, shooter);
}

// F_ji of receiver j from the shooter's hemicube entry f = F_ij and the cells j covers before the
// depth test (both in form-factor units): the closed form from j's centre to the shooter's
// polygons times the visibility the hemicube measured (cells j won over cells j covered).
float receiverFactor(PatchGpu shooter, PatchGpu receiver, float f, float covered) {
    float visibility;
    if (covered > 0.0) {
        visibility = min(1.0, f / covered);
    } else {
        // No cell centre on j at this resolution: visible if in front of the shooter at all:
        // any corner of j in front of the shooter's plane (shooting.cpp says why), and its
        // centre too (a piece cut off above a ceiling only touches the ceiling's plane).
        visibility = 0.0;
        for (uint k = 0u; k < receiver.polygons.y; ++k) {
            PolygonGpu polygon = polygons[receiver.polygons.x + k];
            for (uint c = 0u; c < uint(polygon.corners[0].w); ++c)
                if (dot(polygon.corners[c].xyz - shooter.centreArea.xyz, shooter.normal.xyz) > 0.0) visibility = 1.0;
        }
        if (!(dot(shooter.normal.xyz, receiver.centreArea.xyz - shooter.centreArea.xyz) > 0.0)) visibility = 0.0;
    }
    if (!(visibility > 0.0)) return 0.0;
    // The closed form from the receiver's centre unless it is much larger than the shooter, then
    // from the shooter's, by reciprocity (radiosity/solve/shooting/shooting.cpp says why). Only where the shooter
    // is a point at that distance, and j faces it (the shooter-centred form clips to the
    // shooter's half-space only).
    vec3 d = receiver.centreArea.xyz - shooter.centreArea.xyz;
    bool shooterIsAPoint = shooter.centreArea.w * kShooterPointDistanceRatio * kShooterPointDistanceRatio < dot(d, d);
    bool facesShooter = dot(receiver.normal.xyz, -d) > 0.0;
    // A receiver centre not ahead of the shooter sees the shooter's back: the hemicube's F_ij by
    // reciprocity instead (shooting.cpp says why).
    bool centreAhead = dot(shooter.normal.xyz, d) > 0.0;
    float reverse = !centreAhead ? 0.0
                  : !(receiver.centreArea.w > kReceiverCentredAreaRatio * shooter.centreArea.w && shooterIsAPoint)
                        ? receiverToPatch(receiver, shooter)
                    : facesShooter ? pointToPatch(shooter.centreArea.xyz, shooter.normal.xyz, receiver) *
                                         (shooter.centreArea.w / receiver.centreArea.w)
                                   : 0.0;
    return reverse > 0.0 ? reverse * visibility : f * shooter.centreArea.w / receiver.centreArea.w;
}

// The same, at most min(1, A_i / A_j) (F_ij <= 1) and never negative: a shot's factor before its
// row is scaled (progressive_factor.comp per shot, progressive_factors.comp per shooter).
float cappedReceiverFactor(PatchGpu shooter, PatchGpu receiver, float f, float covered) {
    float value = receiverFactor(shooter, receiver, f, covered);
    return max(min(value, min(1.0, shooter.centreArea.w / receiver.centreArea.w)), 0.0);
}

#endif
