// Camera choice and the camera as command-line options.
#include "cli/camera_choice.h"

#include <cmath>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

Camera chooseCamera(const Scene& scene, const RenderOptions& options) {
    return applyCameraPose(chooseCamera(scene, options.camera), options, scene.worldOrigin);
}

// The pose options are in the file's coordinates; the camera lives in the scene's working frame
// (Scene::worldOrigin subtracted), so the difference is taken in double before it becomes float.
Camera applyCameraPose(Camera camera, const RenderOptions& options, const glm::dvec3& worldOrigin) {
    if (options.eye) camera.position = glm::vec3(glm::dvec3(*options.eye) - worldOrigin);
    if (options.lookAt) {
        const glm::vec3 d = glm::vec3(glm::dvec3(*options.lookAt) - worldOrigin - glm::dvec3(camera.position));
        if (!(glm::length(d) > 0.0f)) throw UsageError("--look-at: must differ from the camera position");
        camera.forward = glm::normalize(d);
    }
    if (options.up) {
        if (!(glm::length(*options.up) > 0.0f)) throw UsageError("--up: must not be zero");
        camera.up = glm::normalize(*options.up);
    }
    if (glm::length(glm::cross(camera.forward, camera.up)) < 1e-6f)
        throw UsageError("--up: must not be parallel to the view direction");
    if (options.yfovDegrees > 0.0f) camera.yfov = glm::radians(options.yfovDegrees);
    return camera;
}

std::string cameraArguments(const Camera& c, const glm::dvec3& worldOrigin) {
    const glm::dvec3 eye = glm::dvec3(c.position) + worldOrigin;
    const glm::dvec3 at = glm::dvec3(c.position + c.forward) + worldOrigin;
    // %.9g round-trips a float exactly (near the origin, where worldOrigin is 0).
    return strf("--eye %.9g,%.9g,%.9g --look-at %.9g,%.9g,%.9g --up %.9g,%.9g,%.9g --yfov %.9g", eye.x, eye.y, eye.z, at.x,
                at.y, at.z, c.up.x, c.up.y, c.up.z, double(glm::degrees(c.yfov)));
}

}  // namespace luz
