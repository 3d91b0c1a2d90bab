// The camera a run uses with its free pose: --camera (cli/scene_camera.h) with any of
// --eye/--look-at/--up/--yfov applied; and the reverse, a camera written as those options (what
// `luz view` prints, so `luz render` can reuse it).
#pragma once

#include <string>

#include "cli/options.h"
#include "cli/scene_camera.h"
#include "scene/scene.h"

namespace luz {

// Throws UsageError for an unknown camera or a degenerate pose (up parallel to the view direction).
Camera chooseCamera(const Scene& scene, const RenderOptions& options);
// The pose options (in the file's coordinates) applied to `camera` (in the scene's working frame,
// Scene::worldOrigin subtracted: the recentring stays invisible on the command line).
Camera applyCameraPose(Camera camera, const RenderOptions& options, const glm::dvec3& worldOrigin = glm::dvec3(0.0));

// "--eye X,Y,Z --look-at X,Y,Z --up X,Y,Z --yfov DEGREES", each number the shortest decimal that
// parses back to the same float (look-at is eye + forward, so the direction survives to ~1e-7;
// the up vector's residue below 1e-6 is printed as 0).
// The camera is in the working frame; the options are written in the file's coordinates.
std::string cameraArguments(const Camera& camera, const glm::dvec3& worldOrigin = glm::dvec3(0.0));

}  // namespace luz
