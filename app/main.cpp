// luz entry point: parse the command line, dispatch, turn errors into one line and an exit status.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <exception>
#include <string_view>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/error.h"
#include "core/log.h"

#include <tbb/global_control.h>

int main(int argc, char** argv) {
    using namespace luz;
    // LUZ_THREADS caps the CPU worker threads (results do not depend on it; tests check that).
    std::unique_ptr<tbb::global_control> threads;
    if (const char* t = std::getenv("LUZ_THREADS"); t && std::atoi(t) > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(std::atoi(t)));
    RenderOptions options;
    try {
        if (argc > 1 && std::string_view(argv[1]) == "bench") return runBench(argc, argv);
        options = parseCommandLine(argc, argv);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "luz: %s\n", e.what());
        return kExitUsage;
    } catch (const Error& e) {
        std::fprintf(stderr, "luz: %s\n", e.what());
        return kExitRuntime;
    }
    log::setQuiet(options.quiet);
    try {
        if (options.command == "help") {
            std::fputs(usageText().c_str(), stdout);
            return kExitOk;
        }
        if (options.command == "render") return runRender(options);
        if (options.command == "info") return runInfo(options);
        if (options.command == "reference") return runReference(options);
        if (options.command == "view") return runView(options);
        std::fprintf(stderr, "luz: '%s' is not implemented yet (see luz --help)\n", options.command.c_str());
        return kExitUsage;
    } catch (const UsageError& e) {
        std::fprintf(stderr, "luz: %s\n", e.what());
        return kExitUsage;
    } catch (const Error& e) {
        std::fprintf(stderr, "luz: %s\n", e.what());
        return kExitRuntime;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "luz: out of memory\n");
        return kExitRuntime;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "luz: internal error: %s\n", e.what());
        return kExitRuntime;
    }
}
