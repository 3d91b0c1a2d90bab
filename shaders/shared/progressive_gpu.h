// Layouts of progressive refinement on the GPU (shooter choice, shot distribution), shared by
// C++ and GLSL. Rows of form factors arrive as 32-bit fixed point (kRowFixedScale), as the GPU
// hemicube reduction writes them.
#ifndef LUZ_SHARED_PROGRESSIVE_GPU_H
#define LUZ_SHARED_PROGRESSIVE_GPU_H

#include "shared/lang.h"

LUZ_NAMESPACE_BEGIN

const uint kSelectWorkgroupSize = 256u;
const uint kDistributeWorkgroupSize = 64u;
// 2^-31: a row entry's unit (rows that can sum to 2 or more take a coarser one: HemicubeGpu::rowUnit,
// passed in FactorPush and FactorBatchPush).
const float kRowFixedScale = 4.656612873077393e-10f;
// Receivers larger than this times the shooter's area take the closed form from the shooter's
// centre, by reciprocity (radiosity/solve/shooting/shooting.cpp, kReceiverCentredAreaRatio).
const float kReceiverCentredAreaRatio = 16.0f;
const float kShooterPointDistanceRatio = 10.0f;  // and only where the shooter's size is under 1/10 of the distance
const float kNearReceiverRatio = 2.0f;  // radiosity/solve/shooting/shooting.h: four points a polygon for near receivers
const float kFarPolygonRatio = 16.0f;   // radiosity/solve/shooting/shooting.h: the closed form's far field

// A patch as the shaders see it: centre and area, normal, its polygons (one, or a group's).
struct PatchGpu {
    vec4 centreArea;  // xyz centre (m), w area (m^2)
    vec4 normal;      // xyz unit normal
    uvec4 polygons;   // x: its first PolygonGpu, y: how many
};

// One planar convex polygon of a patch.
struct PolygonGpu {
    vec4 corners[4];  // xyz; corners[0].w: corner count (3 or 4)
};

// The state of the shooting, one per solve.
struct ShotState {
    vec4 shot;           // unshot radiosity of the current shooter, taken when it was chosen
    uint shooter;        // patch index; n once the solve has stopped (a shot then does nothing)
    uint shots;          // shots so far
    float unshotPower;   // sum over patches of (dB.r + dB.g + dB.b) A before the current shot
    float pad;
};

// Bindings of progressive_select.comp and progressive_distribute.comp (set 0).
const uint kShootBindingPatches = 0u;   // PatchGpu[n]
const uint kShootBindingEmission = 1u;  // vec4[n]
const uint kShootBindingRho = 2u;       // vec4[n]
const uint kShootBindingB = 3u;         // vec4[n]
const uint kShootBindingUnshot = 4u;    // vec4[n]
const uint kShootBindingState = 5u;     // ShotState
const uint kShootBindingRow = 6u;       // uint[n]: fixed-point F_ij of the shooter's hemicube, or F_ji
const uint kShootBindingCoverage = 7u;  // uint[n]: fixed-point cells each patch covers before depth
const uint kShootBindingPolygons = 8u;  // PolygonGpu[]: every patch's polygons
const uint kShootBindingCompensation = 9u;  // vec4[n]: Neumaier compensation of B (float variant)
const uint kShootBindingFactor = 10u;    // float[n]: the shot's F_ji (progressive_factor.comp)
const uint kShootBindingPartials = 11u;  // vec2[groups]: its per-workgroup sums (ShotPartial)
const uint kShootBindingLanding = 12u;   // float[n]: each shooter's landing fraction, -1 before it shot
// With kShootWholeFactors: the shooter's landing fraction, made with its factors
// (progressive_factors.comp), copied to kShootBindingLanding when it shoots.
const uint kShootBindingRowLanding = 13u;  // float[n]
const uint kShootBindings = 14u;

const uint kShootRowIsReceiverFactor = 1u;  // flags: row already holds F_ji (tests feed a matrix column)
// flags: the factors come whole (mirrors and glass: progressive_factors.comp's of the shot's row,
// kFactorShotRow), with kShootChannels one plane of n per channel.
const uint kShootWholeFactors = 2u;
const uint kShootChannels = 4u;

struct ShootPush {
    uint n;
    uint flags;                // kShootRowIsReceiverFactor, kShootWholeFactors, kShootChannels
    uint maxShots;             // the shot limit: later shots of a submission do nothing
    float stopPower;           // tolerance x emitted power: below it later shots do nothing
};

// Patches and elements (Cohen, Greenberg, Immel & Brock 1986): the patches shoot (the select pass
// as above, over the patches), the elements receive (progressive_element_distribute.comp: one
// invocation per element), and each patch's unshot radiosity gathers its elements' shares
// (progressive_element_gather.comp: one invocation per patch, its elements being consecutive, so
// no float atomics). Bindings (set 0) of both:
const uint kElementShootPatches = 0u;       // PatchGpu[patches]: the shooters
const uint kElementShootElements = 1u;      // PatchGpu[elements]: the receivers
const uint kElementShootRho = 2u;           // vec4[elements]
const uint kElementShootReceived = 3u;      // vec4 or dvec4[elements]: light received so far (B_e - E_e)
const uint kElementShootCompensation = 4u;  // vec4[elements]: Neumaier compensation of it (float variant)
const uint kElementShootState = 5u;         // ShotState (shooter: a patch)
const uint kElementShootRow = 6u;           // uint[elements]: fixed-point hemicube row of the shooter (or all rows)
const uint kElementShootCoverage = 7u;      // uint[elements]: fixed-point cells covered before depth (or all)
const uint kElementShootPolygons = 8u;      // PolygonGpu[]: the patches', then the elements'
const uint kElementShootDelta = 9u;         // vec4 or dvec4[elements]: what this shot gave each element
const uint kElementShootFirst = 10u;        // uint[patches + 1]: patch p's elements [first[p], first[p + 1])
const uint kElementShootWeight = 11u;       // float[elements]: A_e / A_p
const uint kElementShootUnshot = 12u;       // vec4 or dvec4[patches]: unshot radiosity
const uint kElementShootSent = 13u;         // vec4 or dvec4[patches]: all each patch has shot
const uint kElementShootFactor = 14u;       // float[elements]: the shot's F_ei (progressive_factor.comp)
const uint kElementShootPartials = 15u;     // vec2[groups]: its per-workgroup sums
const uint kElementShootLanding = 16u;      // float[patches]: each shooter's landing fraction, -1 before
// With kElementShootFactorRows: each shooter's landing fraction, made with its factors
// (progressive_factors.comp), copied to kElementShootLanding when it shoots.
const uint kElementShootRowLanding = 17u;   // float[patches]
const uint kElementShootBindings = 18u;

// Through mirrors and glass (extended form factors) the shot's factors are made whole before it:
// kElementShootFactor holds progressive_factors.comp's, scaled, capped, their specular part added
// (rowStride apart per shooter, or the shooter's alone at 0), and the distribution takes them as
// they are; with kElementShootChannels, three planes of them (R, G, B), each
// patches x elements (rowStride != 0) or elements (rowStride 0) long.
const uint kElementShootFactorRows = 1u;
const uint kElementShootChannels = 2u;

struct ElementShootPush {
    uint elements;
    uint patches;
    uint rowStride;  // 0: row and coverage hold the shooter's; else every shooter's, rowStride apart
    uint flags;      // kElementShootFactorRows, kElementShootChannels
};

// The receiver factors of a shot, before its distribution (progressive_factor.comp, one
// invocation per receiver, for patches and for elements): F_ji by shooting.h's rule, at most
// min(1, A_i / A_j), into factor[j]; each workgroup's sums (x: sum_j A_j F_ji, y: sum_j F_ij of the
// hemicube) into partials[workgroup], from which the distribution scales the shot so it never
// sends more than the shooter's hemicube sees (radiosity/solve/shooting/shooting.h: conserveShot). Bindings:
const uint kFactorShooters = 0u;   // PatchGpu[shooters]
const uint kFactorReceivers = 1u;  // PatchGpu[receivers]
const uint kFactorPolygons = 2u;   // PolygonGpu[]: both's polygons
const uint kFactorState = 3u;      // ShotState
const uint kFactorRow = 4u;        // uint[]: fixed-point hemicube row (or F_ji), rowStride apart per shooter
const uint kFactorCoverage = 5u;   // uint[]: fixed-point cells covered before the depth test
const uint kFactorFirst = 6u;      // uint[shooters + 1]: the shooter's own receivers (kFactorElements)
const uint kFactorOut = 7u;        // float[receivers]
const uint kFactorPartialsOut = 8u;  // vec2[groups]
const uint kFactorBindings = 9u;
// progressive_factors.comp only: the specular part of each cached row (extended form factors,
// HemicubeGpu::cachedThrough), given to the receivers by reciprocity after the direct part's scale.
const uint kFactorThrough = 9u;    // uint[]: fixed point, as kFactorRow
// With tinting mirrors or glass: each channel's specular part (HemicubeGpu::cachedChannelThrough,
// three planes of shooters x receivers), and the factors out in three planes too.
const uint kFactorChannelThrough = 10u;
const uint kFactorBatchBindings = 11u;

const uint kFactorRowIsReceiverFactor = 1u;  // flags: the row holds F_ji already (a matrix column)
const uint kFactorElements = 2u;             // flags: skip first[s] .. first[s + 1], else skip j == s
const uint kFactorThroughSpecular = 4u;      // flags: kFactorThrough holds the rows' specular parts
const uint kFactorThroughChannels = 8u;      // flags: and kFactorChannelThrough each channel's
// progressive_factors.comp, flags: one shot's row, of the shooter state.shooter (kFactorState),
// at offset 0 of the row, coverage and specular parts (a hemicube made inside the shot), into
// factor[0 ..] (planes `receivers` long) and its landing fraction; one workgroup.
const uint kFactorShotRow = 16u;
// progressive_factors.comp, flags, for the column bound on batched rows (shot_balance.comp):
// kFactorDirectOnly makes and scales each row's direct part alone (no specular part added, no
// landing fraction); kFactorFinish takes the factors as they are (balanced) and adds the specular
// parts (with kFactorThroughSpecular) and writes the landing fractions.
const uint kFactorDirectOnly = 32u;
const uint kFactorFinish = 64u;

// shot_balance.comp (radiosity/solve/shooting/shot_balance.h, the CPU's balanceShots): no receiver gathers
// more than its hemisphere over every shooter's batched factors (float[n x n], row s shooter s's).
const uint kBalanceReceivers = 0u;  // PatchGpu[n]: their areas
const uint kBalanceFactors = 1u;    // float[n x n]
const uint kBalanceColumns = 2u;    // float[n]: sum_s F_js per receiver j, this pass
const uint kBalanceTargets = 3u;    // float[n]: what each row delivered before
const uint kBalanceState = 4u;      // uint[kBalanceStateWords], zeroed before the first pass
const uint kBalanceBindings = 5u;
const uint kBalanceMaxPasses = 16u;  // shot_balance.cpp's kMaxPasses
// State words: stopped (a pass found no column above), receivers above 1 and the largest column
// (float bits) before, passes made, then one word per pass: a column was above in it.
const uint kBalanceStopped = 0u;
const uint kBalanceAbove = 1u;
const uint kBalanceLargest = 2u;
const uint kBalancePasses = 3u;
const uint kBalancePassAbove = 4u;
const uint kBalanceStateWords = kBalancePassAbove + kBalanceMaxPasses;
const uint kBalanceModeTargets = 0u;  // a workgroup per row: targets
const uint kBalanceModeColumns = 1u;  // an invocation per receiver: column sums
const uint kBalanceModeRows = 2u;     // a workgroup per row: scale, then give back
struct BalancePush {
    uint n;
    uint mode;
    uint pass;
    uint pad0;
};

struct FactorPush {
    uint receivers;
    uint shooters;
    uint rowStride;  // 0: the row holds the shooter's; else every shooter's, rowStride apart
    uint flags;
    float rowUnit;   // the rows' fixed-point unit (kRowFixedScale, or HemicubeGpu::rowUnit's)
    uint pad0, pad1, pad2;
};

// Batched shooting, where every shooter's row is in the device cache (HemicubeGpu::
// fillShooterCache): the receiver factors depend on geometry only, so each shooter's energy-
// conserving factors are made once for all its shots (progressive_factors.comp: one workgroup per
// shooter, its row's factors, their scale and its landing fraction), and then the shots loop
// inside one dispatch of one workgroup (progressive_shoot.comp: choose, take, distribute, with
// the stop test on the device), with no pass, barrier or host round trip per shot.
// progressive_factors.comp's bindings are kFactor* above, except kFactorPartialsOut, which holds
// float[shooters]: each shooter's landing fraction. Its rows are rowStride = receivers apart.
struct FactorBatchPush {
    uint receivers;
    uint shooters;
    uint firstShooter;  // this dispatch's workgroup 0 (dispatches are split into bounded submissions)
    uint flags;         // kFactorElements, kFactorThroughSpecular, kFactorThroughChannels, kFactorShotRow
    float rowUnit;      // the rows' fixed-point unit (kRowFixedScale, or HemicubeGpu::rowUnit's)
    // The specular part's cap (shooting.h, addSpecularShot): 1, or SpecularPaths::rowBound.
    float specularCap;
    uint pad0, pad1;
};

// progressive_shoot.comp: one workgroup; its invocations own receivers j = lane (mod size).
const uint kShootLoopWorkgroupSize = 64u;
// Shots per dispatch at most: lavapipe cuts a loop after 65 535 iterations (DESIGN.md).
const uint kShootLoopMaxShots = 16384u;
const uint kLoopBindingPatches = 0u;        // PatchGpu[n] (area: the choice's weight)
const uint kLoopBindingRho = 1u;            // vec4[n]
const uint kLoopBindingB = 2u;              // vec4 or dvec4[n]
const uint kLoopBindingUnshot = 3u;         // vec4 or dvec4[n]
const uint kLoopBindingState = 4u;          // ShotState
const uint kLoopBindingFactors = 5u;        // float[n x n]: row s holds F_js of shooter s, scaled and capped
const uint kLoopBindingRowLanding = 6u;     // float[n]: each shooter's landing fraction
const uint kLoopBindingLanding = 7u;        // float[n]: the landing fraction of those that shot, -1 before
const uint kLoopBindingCompensation = 8u;   // vec4[n]: Neumaier compensation of B (float variant)
const uint kLoopBindings = 9u;

struct ShootLoopPush {
    uint n;
    uint maxShots;    // the shot limit (all dispatches)
    float stopPower;  // tolerance x emitted power: the device stops below it
    uint shots;       // shots this dispatch, at most kShootLoopMaxShots
    uint channels;    // 1, or 3: the factors are three planes of n x n, R, G, B (tinting mirrors and glass)
    uint pad0, pad1, pad2;
};

LUZ_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(luz::shared::FactorPush) == 32);
static_assert(sizeof(luz::shared::PatchGpu) == 48);
static_assert(sizeof(luz::shared::PolygonGpu) == 64);
static_assert(sizeof(luz::shared::ShotState) == 32);
static_assert(sizeof(luz::shared::ShootPush) == 16);
static_assert(sizeof(luz::shared::ElementShootPush) == 16);
static_assert(sizeof(luz::shared::FactorBatchPush) == 32);
static_assert(sizeof(luz::shared::ShootLoopPush) == 32);
static_assert(sizeof(luz::shared::BalancePush) == 16);
#endif

#endif
