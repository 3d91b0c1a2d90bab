// The composite of the two passes (Wallace, Cohen, Greenberg 1987, "A Two-Pass Solution to the
// Rendering Equation"): the Gouraud radiosity image, with every pixel whose first visible surface
// is specular (k_r or k_t above zero) replaced by its Whitted ray tree, whose local term is the
// same interpolated radiosity. This is the CPU twin; first hits come from primary rays.
#pragma once

#include <cstddef>

#include "raytrace/whitted_cpu.h"
#include "render/image.h"

namespace luz {

struct ReflectionPassStats {
    size_t specularPixels = 0;
    TraceStats trace;
    double seconds = 0.0;
};

ReflectionPassStats compositeReflections(ImageRGB& image, const TraceScene& scene, const Camera& camera,
                                         const TraceOptions& options);

}  // namespace luz
