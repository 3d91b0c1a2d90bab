// The luz subcommands; each returns the process exit status.
#pragma once

#include <string>
#include <vector>

#include "cli/options.h"

namespace luz {

int runRender(const RenderOptions& options);
int runInfo(const RenderOptions& options);
// `luz reference`: the path-traced ground truth (pathtrace/path_tracer.h).
int runReference(const RenderOptions& options);
int runView(const RenderOptions& options);
// `luz bench view ...` (args[0] == "view").
int runViewBench(const std::vector<std::string>& args);
// Parses its own arguments (argv[1] == "bench").
int runBench(int argc, const char* const* argv);

}  // namespace luz
