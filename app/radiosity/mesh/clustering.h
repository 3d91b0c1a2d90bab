// Patches clustered across surface and primitive boundaries, for models (CAD assemblies) with
// more separate surfaces than the patch budget: every surface is at least one patch, so grouping
// inside surfaces (grouping.h) cannot meet the budget; here nearby patches of the same material
// facing about the same way are merged into one patch of many polygons, not necessarily
// coplanar or adjacent, until the count reaches the target.
//
// After face-cluster radiosity (Willmott, Heckbert & Garland, EGWR 1999), clusters grown bottom
// up as in Garland, Willmott & Heckbert, "Hierarchical face clustering on polygonal surfaces"
// (I3D 2001): greedy pair contraction in order of a cost, here over a proximity graph (the k
// nearest patches of the same material class) instead of the dual graph, since parts do not
// share edges; and volume clusters (Smits, Arvo & Greenberg 1994; Sillion 1995) for the idea of a
// patch standing for disconnected geometry. The cost of merging a and b is the squared diagonal of
// their union's bounding box times (1 + 4 (1 - |sum A n| / sum A)): compact, flat merges first,
// so patches end up of similar extent. Hard rules (what the tests check):
// - same material class: materials equal in every optical property (CAD exports repeat one
//   finish as a material per part); a patch keeps one material, so its rho and E are its
//   members' (their area-weighted mean, trivially), and emitters join only identical emitters;
// - normal cone: every member polygon's normal within coneDegrees of the cluster's normal, the
//   area-weighted mean of its polygons' (bounded through each member patch's own cone);
// - proximity: the cluster's bounding box diagonal at most maxExtent metres.
// Where no merge the rules allow is left above the target, they are relaxed in steps (cone +15
// degrees up to 60, extent x1.5, four steps at most); the report says the rules kept.
//
// What a cluster patch means to the stages that use it, and the approximations made:
// - hemicube (hemicube_cpu / hemicube_gpu): one hemicube at the cluster's centre (the centroid
//   of its largest polygon among those facing within 10 degrees of the mean normal where there
//   are some), along the mean normal; each polygon is drawn and back-face
//   tested with its own plane, and the cluster's own polygons are skipped (F_ii = 0). So a
//   non-planar cluster is treated as planar: its view of the scene is taken from one point and
//   one orientation, the "isotropic/planar cluster" approximation of Sillion (1995) and Smits et
//   al. (1994), with its error of order the cone angle and the extent over the distance; members
//   shadowing each other are not modelled.
// - shooting (shooting.cpp): the closed form from a point to every polygon of a receiving cluster
//   is summed. Polygons of one surface never overlap; polygons of a cluster may overlap as seen
//   from the point (a face above another, both facing it), and then the sum overstates the solid
//   angle; the hemicube visibility scales it. The energy bound of a shot is shooting.cpp's concern.
// - vertex radiosity (vertex_radiosity.cpp): a cluster is a grouped patch, so its vertices get
//   Shepard interpolation over the patches around them, as grouped patches do.
// - contacts (contacts.cpp) run before clustering, on patches of one surface each.
#pragma once

#include <cstdint>

#include "radiosity/mesh/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

struct ClusteringSettings {
    uint32_t targetPatches = 2000;  // stop merging at this count
    float coneDegrees = 30.0f;      // every polygon's normal within this of its cluster's normal
    float maxExtent = 1.0f;         // metres: the largest bounding box diagonal of a cluster
    uint32_t neighbours = 12;       // proximity graph: each patch's nearest of its class
};

// Merges the patches of `mesh` (in place) until there are at most settings.targetPatches or no
// allowed merge is left. Vertices are kept; patches are renumbered, in order of their first
// member. Deterministic.
ClusteringReport clusterPatches(const Scene& scene, PatchMesh& mesh, const ClusteringSettings& settings);

// Closest point to p on triangle abc (Ericson, "Real-Time Collision Detection", 5.1.5).
glm::dvec3 closestPointOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

// Same material class: equal optical properties (textured materials only equal themselves).
bool sameMaterialClass(const Material& a, const Material& b);

}  // namespace luz
