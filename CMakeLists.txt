# luz: hemicube radiosity and Whitted ray tracing on Vulkan.
cmake_minimum_required(VERSION 3.25)
project(luz VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache, when the machine has it, makes rebuilds in several checkouts cheap (set CCACHE_BASEDIR
# to their common parent for hits across checkouts). It is never required.
find_program(LUZ_CCACHE ccache)
if(LUZ_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${LUZ_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LUZ_CCACHE})
endif()

option(LUZ_BUILD_TESTS "Build the test suite" ON)
option(LUZ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LUZ_FUZZ "Build the libFuzzer targets (clang): tools/fuzz_loader.sh" OFF)
option(LUZ_PCH "Precompile the standard, GLM, TBB and GoogleTest headers (app/precompiled.h)" ON)

if(LUZ_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LUZ_SANITIZE)
  # -g1 (line tables) after the build type's -g: reports keep file and line, the build takes
  # about 0.75 of the time. -O1 after its -O2, as the AddressSanitizer documentation suggests for
  # usable reports: under both sanitizers gcc compiles a source at -O1 in about 0.63 of -O2's CPU
  # time (radiosity/solve/shooting/shooting.cpp, 2026-12-24), and the pass's tests spend most of their time in
  # the uninstrumented Vulkan driver.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(third_party)
add_subdirectory(shaders)
add_subdirectory(app)
add_subdirectory(tools/embree_anchor)  # only when Embree 3 is installed (benchmark only)

if(LUZ_FUZZ)
  add_executable(scene_loader_fuzz tests/fuzz/scene_loader_fuzz.cpp)
  target_link_libraries(scene_loader_fuzz PRIVATE luz_core)
  target_link_options(scene_loader_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(scene_loader_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()

if(LUZ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
