#version 450
// The hemicube frame of the patch progressive refinement chose on the GPU (ShotState::shooter):
// the CPU's placement and rotation (shared/hemicube.h), written where the setup pass reads frames.
// patches[s].info.zw: the items its hemicube does not draw (itself, or its elements).
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"
#include "shared/progressive_gpu.h"

layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Patches { HemicubePatch patches[]; };
layout(std430, binding = 1) writeonly buffer Frames { HemicubeFrame frames[]; };
layout(std430, binding = 2) readonly buffer State { ShotState state; };
layout(std430, binding = 3) buffer Cached { uint cached[]; };  // per patch: its row is in the cache
layout(std430, binding = 4) writeonly buffer Indirect { uvec4 dispatches[3]; };
layout(std430, binding = 5) writeonly buffer Draws { uint draws[]; };  // VkDrawIndexedIndirectCommand x 5
layout(push_constant) uniform Push { HemicubeShooterPush pc; };

void main() {
    bool stopped = state.shooter >= pc.shooterCount;  // the solve has stopped: draw nothing
    uint s = min(state.shooter, pc.shooterCount - 1u);
    vec3 z = patches[s].normal.xyz;
    vec3 x = hemicubeTangent(z, hemicubeRotation(s));
    vec3 y = cross(z, x);
    frames[0].eye = vec4(patches[s].centre.xyz + z * pc.eyeOffset, 1.0);
    frames[0].axisX = vec4(x, 0.0);
    frames[0].axisY = vec4(y, 0.0);
    frames[0].axisZ = vec4(z, 0.0);
    uint hit = stopped ? 1u : (pc.useCache != 0u ? cached[s] : 0u);
    if (pc.useCache != 0u && !stopped) cached[s] = 1u;  // filled by hemicube_cache.comp after this shot's passes
    frames[0].info = uvec4(patches[s].info.z, hit, patches[s].info.w, s);  // its own items not drawn
    // The passes of this shot: nothing at all for a cached row (and no stale draws).
    uint n = pc.resolution;
    uint runsPerRow = (n + kHemicubeReduceRun - 1u) / kHemicubeReduceRun;
    uint on = hit != 0u ? 0u : 1u;
    dispatches[kHemicubeIndirectSetup] = uvec4(on * ((pc.polygonCount + kHemicubeSetupGroupSize - 1u) / kHemicubeSetupGroupSize), 1u, 1u, 0u);
    dispatches[kHemicubeIndirectCompact] = uvec4(on * ((kHemicubeFaces + kHemicubeCompactGroupSize - 1u) / kHemicubeCompactGroupSize), 1u, 1u, 0u);
    dispatches[kHemicubeIndirectReduce] = uvec4(on * ((3u * n * runsPerRow + kHemicubeReduceGroupSize - 1u) / kHemicubeReduceGroupSize), 1u, 1u, 0u);
    if (hit != 0u)
        for (uint k = 0u; k < kHemicubeFaces * kHemicubeDrawWords; ++k) draws[k] = 0u;
}
