#version 450
// Progressive refinement's row cache on the GPU: a shooter chosen again gets its earlier row and
// coverage back (its hemicube passes drew nothing), a new one stores them; either way the solver's
// row and coverage buffers receive them. Shooters repeat several times before convergence.
#extension GL_GOOGLE_include_directive : require
#include "shared/hemicube_gpu.h"
#include "shared/progressive_gpu.h"

layout(local_size_x = kDistributeWorkgroupSize) in;
layout(std430, binding = 0) readonly buffer Frames { HemicubeFrame frames[]; };
layout(std430, binding = 1) readonly buffer Rows { uint rows[]; };          // this shot's row
layout(std430, binding = 2) readonly buffer Coverage { uint coverage[]; };  // this shot's coverage
layout(std430, binding = 3) buffer RowCache { uint rowCache[]; };           // shooters x items
layout(std430, binding = 4) buffer CoverageCache { uint coverageCache[]; };
layout(std430, binding = 5) writeonly buffer OutRow { uint outRow[]; };
layout(std430, binding = 6) writeonly buffer OutCoverage { uint outCoverage[]; };
layout(push_constant) uniform Push { HemicubeShooterPush pc; };

void main() {
    uint j = gl_GlobalInvocationID.x;
    if (j >= pc.patchCount) return;
    uint s = frames[0].info.w;  // the shooter
    if (pc.useCache == 0u) {
        outRow[j] = rows[j];
        outCoverage[j] = coverage[j];
        return;
    }
    uint k = s * pc.patchCount + j;
    if (frames[0].info.y != 0u) {  // cached, or the solve has stopped (the distribution ignores it)
        outRow[j] = rowCache[k];
        outCoverage[j] = coverageCache[k];
    } else {
        rowCache[k] = rows[j];
        coverageCache[k] = coverage[j];
        outRow[j] = rows[j];
        outCoverage[j] = coverage[j];
    }
}
