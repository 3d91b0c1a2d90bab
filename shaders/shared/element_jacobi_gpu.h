// Layouts of the element Jacobi sweep (element_jacobi.comp, element_patch_mean.comp), shared by
// C++ and GLSL: patches and elements, B_e = E_e + rho_e sum_p F_e,p B_p with B_p the area mean of
// p's elements (radiosity/elements/element_gathering.h).
#ifndef LUZ_SHARED_ELEMENT_JACOBI_GPU_H
#define LUZ_SHARED_ELEMENT_JACOBI_GPU_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

// element_jacobi.comp: one workgroup per element row of F (its invocations stride the patches).
const uint kElementJacobiWorkgroupSize = 64u;
const uint kElementJacobiBindingF = 0u;         // float F[elements * patches], element-major (x channels)
const uint kElementJacobiBindingEmission = 1u;  // vec4 E[elements] (xyz used)
const uint kElementJacobiBindingRho = 2u;       // vec4 rho[elements]
const uint kElementJacobiBindingIn = 3u;        // B_e this sweep reads: vec4 or dvec4 [elements]
const uint kElementJacobiBindingOut = 4u;       // B_e it writes
const uint kElementJacobiBindingPatch = 5u;     // B_p: the area means of the B_e read
const uint kElementJacobiBindingResidual = 6u;  // uint[2]: max |B_out - B_in|, max B_in (float bits)

// element_patch_mean.comp: one invocation per patch, its elements in order (deterministic).
const uint kPatchMeanWorkgroupSize = 64u;
const uint kPatchMeanBindingElements = 0u;  // B_e (the sweep's output)
const uint kPatchMeanBindingWeight = 1u;    // A_e / A_p [elements], float (double with LUZ_F64)
const uint kPatchMeanBindingFirst = 2u;     // uint first[patches + 1]
const uint kPatchMeanBindingPatch = 3u;     // B_p written

struct ElementJacobiPush {
    uint elements;
    uint patches;
    uint rowOffset;  // first element row of this dispatch (at most 65535 workgroups per dispatch)
    // 3 where mirrors or glass tint (ElementMatrix::channels): channel c's block of F at
    // c elements patches; 1: one block for all three.
    uint channels;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::ElementJacobiPush) == 16);
#endif

#endif
