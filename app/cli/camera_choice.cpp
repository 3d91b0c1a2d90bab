// Camera choice and the camera as command-line options.
#include "cli/camera_choice.h"

#include <charconv>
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

namespace {

// The shortest decimal that parses back to the same float (std::to_chars): 0.278, not 0.277999997.
std::string shortest(double value) {
    char text[32];
    const auto [end, ec] = std::to_chars(text, text + sizeof(text), float(value));
    return ec == std::errc() ? std::string(text, end) : strf("%.9g", value);
}

std::string triple(const glm::dvec3& v) { return shortest(v.x) + "," + shortest(v.y) + "," + shortest(v.z); }

}  // namespace

std::string cameraArguments(const Camera& c, const glm::dvec3& worldOrigin) {
    const glm::dvec3 eye = glm::dvec3(c.position) + worldOrigin;
    const glm::dvec3 at = glm::dvec3(c.position + c.forward) + worldOrigin;
    // The up vector is a direction, normalised when parsed: components below 1e-6 are rounding
    // residue of the rotations (2.2e-16 for an exact 0) and turn it by less than 1e-6 rad.
    glm::dvec3 up = glm::dvec3(c.up);
    for (int k = 0; k < 3; ++k)
        if (std::abs(up[k]) < 1e-6) up[k] = 0.0;
    return "--eye " + triple(eye) + " --look-at " + triple(at) + " --up " + triple(up) + " --yfov " +
           shortest(glm::degrees(double(c.yfov)));
}

}  // namespace luz
