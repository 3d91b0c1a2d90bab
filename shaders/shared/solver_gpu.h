// Layouts of the GPU radiosity solvers (compute shaders), shared by C++ and GLSL.
#ifndef LUZ_SHARED_SOLVER_GPU_H
#define LUZ_SHARED_SOLVER_GPU_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// One workgroup per row of F: its invocations stride the row and reduce in shared memory.
const uint kJacobiWorkgroupSize = 128u;

// Bindings of jacobi.comp (all storage buffers, set 0).
const uint kJacobiBindingF = 0u;          // float F[n * n], row-major
const uint kJacobiBindingEmission = 1u;   // vec4 E[n] (xyz used)
const uint kJacobiBindingRho = 2u;        // vec4 rho[n]
const uint kJacobiBindingIn = 3u;         // B this sweep reads: vec4[n] (float) or dvec4[n] (double)
const uint kJacobiBindingOut = 4u;        // B it writes
const uint kJacobiBindingResidual = 5u;   // uint[2]: max |B_out - B_in| and max B_in, as float bits

struct JacobiPush {
    uint n;
    uint rowOffset;  // first row of this dispatch (long jobs are split into bounded submissions)
    uint channels;   // 1, or 3: F holds three n x n blocks, R, G, B (tinting mirrors and glass)
    uint pad1;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::JacobiPush) == 16);
#endif

#endif
