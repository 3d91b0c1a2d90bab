// The luz subcommands; each returns the process exit status.
#pragma once

#include "cli/options.h"

namespace luz {

int runRender(const RenderOptions& options);
int runInfo(const RenderOptions& options);

}  // namespace luz
