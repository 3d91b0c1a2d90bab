#version 450
// Hemicube item buffer, vertex stage: one quad per patch a face sees, over the setup pass's padded box, carrying its exact tests.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"

layout(set = 0, binding = kHemicubeSetupsBinding, std430) readonly buffer Setups { HemicubeSetup setups[]; };
layout(set = 0, binding = kHemicubeSeenBinding, std430) readonly buffer Seen { uint seen[]; };  // compacted
layout(push_constant) uniform Push { HemicubeRasterPush pc; };
layout(location = kHemicubeInfoLocation) flat out uvec2 outInfo;
layout(location = kHemicubeEdgeLocation) flat out vec3 outEdge[kHemicubeMaxEdges];
layout(location = kHemicubeDepthLocation) flat out vec3 outDepth;

void main() {
    const uint quadCorner = uint(gl_VertexIndex) & 3u;
    const uint slot = pc.setupBase + seen[pc.setupBase + (uint(gl_VertexIndex) >> 2u)];
    const vec4 box = setups[slot].box;
    // Flat attributes (the same on all four corners) rather than fragment-stage buffer reads:
    // far cheaper per fragment on a CPU rasterizer.
    outInfo = setups[slot].info.xy;
    for (uint k = 0u; k < (outInfo.y & 0xFFu); ++k) outEdge[k] = setups[slot].edge[k].xyz;
    outDepth = setups[slot].depth.xyz;
    const vec2 p = vec2((quadCorner & 1u) != 0u ? box.z : box.x, (quadCorner & 2u) != 0u ? box.w : box.y);
    // Face coordinates to NDC: x = a; y = b on the top face, 2 b - 1 on the sides (b in [0, 1]).
    // Depth comes from the fragment stage.
    gl_Position = vec4(p.x, pc.face == kHemicubeTopFace ? p.y : 2.0 * p.y - 1.0, 0.5, 1.0);
}
