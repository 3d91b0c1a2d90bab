#version 450
// Hemicube item buffer, fragment stage: the CPU's coverage test and inverse depth at the cell centre; writes the patch (kHemicubeBackFace for a back face).
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"

layout(push_constant) uniform Push { HemicubeRasterPush pc; };
layout(location = kHemicubeInfoLocation) flat in uvec2 inInfo;  // HemicubeSetup::info.xy
layout(location = kHemicubeEdgeLocation) flat in vec3 inEdge[kHemicubeMaxEdges];
layout(location = kHemicubeDepthLocation) flat in vec3 inDepth;
layout(location = 0) out uint outItem;
// Progressive refinement's visibility: every cell a front-facing patch covers, occluded or not.
// The shader writes depth, so it runs before the depth test for every covered cell.
layout(set = 0, binding = kHemicubeCoverageBinding, std430) buffer Coverage { uint coverage[]; };
layout(set = 0, binding = kHemicubeCellDeltaBinding, std430) readonly buffer CellDelta { uint cellDelta[]; };

void main() {
    // The cell centre exactly as hemicubeCellCentre computes it on the CPU.
    const uint i = uint(gl_FragCoord.x) - pc.originX;
    const uint j = uint(gl_FragCoord.y) - pc.originY;
    precise float a = -1.0 + (float(i) + 0.5) * pc.cell;
    precise float b = (pc.face == kHemicubeTopFace ? -1.0 : 0.0) + (float(j) + 0.5) * pc.cell;

    // The CPU's edge test, operation for operation.
    const uint count = inInfo.y & 0xFFu;
    for (uint k = 0u; k < count; ++k) {
        precise float rowTerm = inEdge[k].y * b + inEdge[k].z;
        precise float e = inEdge[k].x * a + rowTerm;
        const bool inclusive = (inInfo.y & (1u << (8u + k))) != 0u;
        if (inclusive ? !(e >= 0.0) : !(e > 0.0)) discard;
    }
    // Inverse depth in the CPU's order (the near plane clipped the edges above). Stored depth is
    // w times a power of two <= near / 2, so in (0, 1): exact, and order and ties are the CPU's.
    precise float wRow = inDepth.y * b + inDepth.z;
    precise float w = inDepth.x * a + wRow;
    if (!(w > 0.0)) discard;  // the CPU's depth test against its cleared 0 rejects these too
    if (pc.coverage != 0u && inInfo.x != kHemicubeBackFace)
        atomicAdd(coverage[pc.coverageBase + inInfo.x], cellDelta[uint(gl_FragCoord.y) * pc.resolution + i]);
    precise float depth = w * pc.depthScale;
    // A back face is one float step farther (the CPU's nextafter before its exact power-of-two
    // scaling): a front face at the same depth wins, as on the CPU (double-sided surfaces).
    if (inInfo.x == kHemicubeBackFace) depth = uintBitsToFloat(floatBitsToUint(depth) - 1u);
    gl_FragDepth = depth;
    outItem = inInfo.x;
}
