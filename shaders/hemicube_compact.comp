#version 450
// Hemicube compaction: per (hemicube, face), rewrites the seen flags into the ordered list of patches the face sees and sets its indirect draw.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"

layout(local_size_x = kHemicubeCompactGroupSize) in;
layout(set = 0, binding = kHemicubeSeenBinding, std430) buffer Seen { uint seen[]; };
layout(set = 0, binding = kHemicubeDrawsBinding, std430) writeonly buffer Draws { uint draws[]; };
layout(push_constant) uniform Push { HemicubeSetupPush pc; };

void main() {
    const uint drawIndex = gl_GlobalInvocationID.x;  // hemicube * 5 + face
    if (drawIndex >= pc.hemicubes * kHemicubeFaces) return;
    const uint base = drawIndex * pc.polygonCount;
    // In place: entry `count` is written only after entries up to p >= count were read.
    uint count = 0u;
    for (uint p = 0u; p < pc.polygonCount; ++p) {
        if (seen[base + p] != 0u) {
            seen[base + count] = p;
            ++count;
        }
    }
    const uint d = drawIndex * kHemicubeDrawWords;
    draws[d + 0u] = 6u * count;  // indexCount: one quad per patch seen
    draws[d + 1u] = 1u;          // instanceCount
    draws[d + 2u] = 0u;          // firstIndex
    draws[d + 3u] = 0u;          // vertexOffset
    draws[d + 4u] = 0u;          // firstInstance
}
