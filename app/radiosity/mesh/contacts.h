// No light leaks where surfaces meet or cross, after Baum, Mann, Smith & Winget, "Making Radiosity
// Usable: Automatic Preprocessing and Meshing Techniques for the Generation of Accurate Radiosity
// Solutions" (SIGGRAPH 1991), section 3: receiving surfaces are split along the lines where other
// surfaces touch or pierce them, so no patch straddles a contact (a patch whose centre lies under a
// box would otherwise be dark in full, or lit in full and light the floor under the box), and the
// parts hidden inside closed geometry are removed: they get no hemicube and receive and shoot
// nothing.
//
// - A contact is a scene triangle that crosses a patch's plane, or touches it along an edge (a box
//   side standing on a floor), where the intersection segment runs through the patch's interior.
//   Triangles within 2 degrees of the patch's plane do not cut it (they are its own, slightly warped
//   surface, or lie on it). The segments cut the patch one after the other: each splits, along its
//   whole line, only the pieces whose interior the segment itself passes through (a binary space
//   partition by the segments, an autopartition), so every piece stays convex and lies on one side
//   of every contact, and pieces the contact does not reach stay whole: a convex n-gon outline (a
//   tube standing on a block) makes n + 1 pieces of a patch it lies in (before the T-junction fans
//   below), not the O(n^2) of n full lines. The
//   pieces are new patches of the same surface.
// - Cut points on a shared edge are shared, so the cut neighbours conform; a neighbour that the line
//   does not reach gets the cut point as a T-junction on its edge and is split into a fan around it,
//   so the Gouraud mesh stays crack-free (the mesher's no-T-junction guarantee is kept).
// - A patch is hidden when every ray from just above its centre (the hemicube's eye, 48 directions
//   over its hemisphere) and from just inside each of its corners first meets the back of a one-sided
//   surface: it lies inside closed geometry (the floor under a box) or behind a touching surface.
//   Hidden patches are culled (they would draw black anyway; a hidden emitter's light could only
//   fall on the backs of one-sided surfaces, which absorb it). The test is
//   conservative: one ray that escapes or meets a front face keeps the patch.
#pragma once

#include <cstddef>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/shooting/shooting.h"
#include "scene/scene.h"

namespace luz {

// Splits `mesh` (made from `scene` by the mesher) along contacts and culls hidden patches.
// Deterministic; keeps the mesh conforming.
ContactReport resolveContacts(const Scene& scene, PatchMesh& mesh);

// A segment test over the scene's triangles (a BVH; either side blocks) for shootingFactors. The
// first and last 1e-5 of the scene diagonal (the hemicube's eye offset) are not tested, so the
// surfaces the ends lie on never block.
SegmentClearFn sceneSegmentTest(const Scene& scene);

}  // namespace luz
