// Sanitizer defaults for the luz program in a LUZ_SANITIZE build: luz always loads the Vulkan
// driver, whose llvmpipe/LLVM allocations outlive dlclose and cannot be attributed or suppressed
// (see tests/support/sanitizer_options.cpp), so leak checking is off here; everything else halts.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
