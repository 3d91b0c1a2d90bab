// The view luz uses when a scene has no camera: the bounds framed as defaultCamera frames them,
// seen from the side that shows the most front faces.
#pragma once

#include <string>

#include "scene/scene.h"

namespace luz {

struct DefaultView {
    Camera camera;
    std::string side;  // "+Z", "-X", "+X+Y-Z", ... : where the camera sits relative to the centre
    float score = 0.0f;  // fraction of probe rays whose nearest hit shows a front face, minus back faces
};

// Candidates: the 6 axis and 8 diagonal directions from the bounds' centre, each at the distance
// where the bounding sphere fills a 45-degree field of view. Each is probed with a 24 x 24 grid of
// primary rays (BVH): a ray scores +1 when the nearest surface it meets faces the camera (or is
// double-sided) and -1 when it meets the back of one-sided geometry, which the raster pass culls,
// so the image would look through it. +Z, the documented default, is kept unless another side
// scores clearly higher (1.25 times and by 0.05 of the rays).
DefaultView defaultView(const Scene& scene);

}  // namespace luz
