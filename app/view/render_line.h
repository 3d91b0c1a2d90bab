// What P prints besides the camera: the `luz render` options that make the image the window shows,
// so the printed line alone reproduces the view (issue 21). The window draws luz render's image:
// --direct pixel or patch as its L toggle stands (pixel's --light-samples where given), with the
// reflection pass as its panel toggle stands, on the mesh and
// solve the view was started with (the quality preset already applied: the patch budget and the
// hemicube are printed, not the preset's name). Options that do not change the image (--accel, the
// memory budget, the hemicube raster mode) are left out; the rest only where they differ from
// luz render's defaults.
#pragma once

#include <string>

#include "cli/options.h"

namespace luz::view {

// " --direct pixel|patch --reflections on|off --max-patches N --hemicube N ..." (a leading space).
std::string viewImageArguments(const RenderOptions& effective, bool reflectionsOn, bool directPixel);

}  // namespace luz::view
