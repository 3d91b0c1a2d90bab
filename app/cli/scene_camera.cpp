// Camera choice for the commands that render a scene.
#include "cli/scene_camera.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "render/default_view.h"

namespace luz {

Camera chooseCamera(const Scene& scene, const std::string& wanted) {
    if (wanted.empty()) {
        if (!scene.cameras.empty()) return scene.cameras.front();
        const DefaultView view = defaultView(scene);
        log::info(strf("no camera in the scene: the default view frames its bounds from the %s side", view.side.c_str()));
        return view.camera;
    }
    for (size_t i = 0; i < scene.cameras.size(); ++i)
        if (scene.cameras[i].name == wanted || std::to_string(i) == wanted) return scene.cameras[i];
    throw UsageError("--camera: the scene has no camera '" + wanted + "' (it has " + std::to_string(scene.cameras.size()) +
                     (scene.cameras.empty() ? ")" : ": 0.." + std::to_string(scene.cameras.size() - 1) + " or by name)"));
}

uint32_t imageHeight(const Camera& camera, uint32_t width, uint32_t height) {
    if (height) return height;
    return camera.aspectRatio > 0.0f ? std::max(1u, uint32_t(std::lround(width / camera.aspectRatio))) : width;
}

}  // namespace luz
