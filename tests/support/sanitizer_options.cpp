// Sanitizer defaults baked into each test binary (read by the runtimes before main). Leak checking
// is off only in binaries that load the Vulkan driver: Mesa's llvmpipe and LLVM keep allocations
// past dlclose, which LeakSanitizer then reports as "<unknown module>" and cannot be suppressed by
// name. luz's own Vulkan objects are RAII; the CPU and loader tests keep full leak checking.
extern "C" const char* __asan_default_options() {
#if LUZ_TEST_USES_VULKAN
    return "detect_leaks=0:abort_on_error=0";
#else
    return "detect_leaks=1:abort_on_error=0";
#endif
}

extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
