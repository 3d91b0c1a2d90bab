# One GoogleTest binary per *_test.cpp; every test case is its own ctest entry. Every test binary
# shares support/test_main.cpp, which turns Vulkan validation on (LUZ_VALIDATION=1: any validation
# error fails the test, see app/vk/context.h) whether ctest or a person runs it.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(luz_test_support STATIC support/test_support.cpp support/test_main.cpp support/radiosity_system.cpp
  support/fine_meshes.cpp support/gltf_writer.cpp support/cad_assembly.cpp)
target_link_libraries(luz_test_support PUBLIC luz_core GTest::gtest)
target_include_directories(luz_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(luz_test_support PUBLIC
  LUZ_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  LUZ_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LUZ_BINARY="$<TARGET_FILE:luz>"
  LUZ_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# Test binaries that load the Vulkan driver (sanitizer leak checking off there, see
# support/sanitizer_options.cpp).
set(LUZ_VULKAN_TESTS cli_test render_test stage_plan_test jacobi_gpu_test progressive_gpu_test gpu_hemicube_test
  lights_render_test wild_test grouping_gpu_test
  ray_pass_test view_logic_test view_window_test tradeoff_test sky_test)

# issue 7 item 4, on its own line so additions above do not conflict with it
list(APPEND LUZ_VULKAN_TESTS stability_gpu_test)
# issue 5: GPU highlights, on its own line too
list(APPEND LUZ_VULKAN_TESTS highlight_gpu_test)
# issue 9: patches and elements on the GPU
list(APPEND LUZ_VULKAN_TESTS elements_gpu_test)
# issue 9 item 1: the element Jacobi sweep on the GPU
list(APPEND LUZ_VULKAN_TESTS element_gathering_gpu_test)
# issue 16: energy-conserving shots and physical bounds on the device
list(APPEND LUZ_VULKAN_TESTS shot_energy_gpu_test open_scene_test)
# issue 18: the two-pass image (--direct pixel) on both devices
list(APPEND LUZ_VULKAN_TESTS direct_pixel_test antialias_test)
# issue 20 item 3: float32 against float64 sums on the GPU
list(APPEND LUZ_VULKAN_TESTS float_accumulation_gpu_test)
# issue 19 item 1: extended form factors on the device
list(APPEND LUZ_VULKAN_TESTS extended_form_factor_gpu_test)

# issue 21: real key taps through X and GLFW into the window layer (run by view_window_test).
add_executable(view_key_probe support/view_key_probe.cpp)
target_link_libraries(view_key_probe PRIVATE luz_core ${CMAKE_DL_LIBS})
# ... and into a running luz view (the whole path to the viewer's actions).
add_executable(view_key_sender support/view_key_sender.cpp)
target_link_libraries(view_key_sender PRIVATE ${CMAKE_DL_LIBS})

# Under LUZ_SANITIZE the test sources themselves are compiled without the instrumentation: their
# bodies are assertions around calls into luz_core, which is instrumented, as are the support
# library here and luz itself, and the runtimes are linked into every binary (add_link_options).
# Instrumented they took 2.65x the CPU time (cli_test.cpp 19.1 s against 7.2 s, 2026-12-24), 380
# of the sanitizer tree's 620 CPU-s. (Inline and template code a test source shares with luz_core
# may then be linked from the test's uninstrumented copy: less checking there, no false reports.)
# LUZ_SANITIZED tells a test it runs in that tree (__SANITIZE_ADDRESS__ is not defined in it).
set(LUZ_TEST_SOURCE_OPTIONS -O1)
if(LUZ_SANITIZE)
  list(APPEND LUZ_TEST_SOURCE_OPTIONS -fno-sanitize=all)
  target_compile_definitions(luz_test_support PUBLIC LUZ_SANITIZED=1)
endif()

# One precompiled header for every test binary (tests/support/test_precompiled.h), built by an
# object library with the test sources' flags (LUZ_TEST_SOURCE_OPTIONS) and reused by each: gcc accepts it
# because the per-test definition (LUZ_KEY_PROBE) does not appear in it.
if(LUZ_PCH)
  add_library(luz_test_pch OBJECT support/test_pch.cpp)
  target_link_libraries(luz_test_pch PRIVATE luz_test_support)
  target_compile_options(luz_test_pch PRIVATE ${LUZ_TEST_SOURCE_OPTIONS})
  target_precompile_headers(luz_test_pch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/test_precompiled.h)
endif()

# The sanitizer defaults (support/sanitizer_options.cpp) in its two variants, compiled once each
# and linked into every test binary as objects (a static library would not do: the runtimes ask
# for them through weak references, which never pull a member out of an archive). Compiled per
# binary they were 8 % of the Release build's CPU time (53 copies with the test PCH).
add_library(luz_sanitizer_options OBJECT support/sanitizer_options.cpp)
add_library(luz_sanitizer_options_vulkan OBJECT support/sanitizer_options.cpp)
target_compile_definitions(luz_sanitizer_options_vulkan PRIVATE LUZ_TEST_USES_VULKAN=1)

file(GLOB LUZ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${LUZ_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE luz_test_support)
  # The test bodies are assertions around calls into luz_core (built with the tree's own
  # optimisation): -O1 compiles them in about 0.65 of -O3's time (and of -O2's under the
  # sanitizers), which is most of the suite's build.
  target_compile_options(${name} PRIVATE ${LUZ_TEST_SOURCE_OPTIONS})
  if(LUZ_PCH)
    target_precompile_headers(${name} REUSE_FROM luz_test_pch)
  endif()
  if(name IN_LIST LUZ_VULKAN_TESTS)
    target_link_libraries(${name} PRIVATE luz_sanitizer_options_vulkan)
  else()
    target_link_libraries(${name} PRIVATE luz_sanitizer_options)
  endif()
  add_dependencies(${name} luz)
  if(name STREQUAL "view_window_test")
    add_dependencies(${name} view_key_probe view_key_sender)
    target_compile_definitions(${name} PRIVATE LUZ_KEY_PROBE="$<TARGET_FILE:view_key_probe>"
                               LUZ_KEY_SENDER="$<TARGET_FILE:view_key_sender>")
  endif()
  # The window tests each start an X server with xvfb-run -a, which picks a display number
  # racily: one at a time.
  set(lock "")
  if(name STREQUAL "view_window_test")
    set(lock RESOURCE_LOCK xvfb)
  endif()
  # The path-traced anchors measure accuracy (minutes of path tracing); setup.sh --test runs them
  # in the release pass only: the sanitizer pass covers their code through reference_test.
  set(labels "")
  if(name STREQUAL "anchor_test")
    set(labels LABELS accuracy)
  endif()
  # Properties before DISCOVERY_TIMEOUT: after it they are not properties (the xvfb lock was lost
  # that way until 2026-12).
  gtest_discover_tests(${name} PROPERTIES TIMEOUT 600 ${lock} ${labels} DISCOVERY_TIMEOUT 60)
endforeach()

# Headers shared with GLSL must compile as GLSL too (the C++ side is compiled by every test).
add_test(NAME shared_punctual_glsl
  COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${PROJECT_SOURCE_DIR}/shaders
          -o ${CMAKE_CURRENT_BINARY_DIR}/punctual_check.spv ${CMAKE_CURRENT_SOURCE_DIR}/glsl/punctual_check.comp)

# The Khronos glTF validator (npm package gltf-validator, installed locally by the script) over every
# shipped scene and over the wild test set: no errors allowed. Where node or npm is missing or the
# package cannot be installed: skipped (exit 77) on a developer machine, a failure in CI (CI=true).
file(GLOB LUZ_WILD_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/wild/*.gltf)
add_test(NAME GltfValidator.ShippedScenes COMMAND ${PROJECT_SOURCE_DIR}/tools/validate_gltf.sh)
add_test(NAME GltfValidator.WildTestSet COMMAND ${PROJECT_SOURCE_DIR}/tools/validate_gltf.sh ${LUZ_WILD_SCENES})
set_tests_properties(GltfValidator.ShippedScenes GltfValidator.WildTestSet PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK gltf_validator_install)

# issue 16 items 4-5: the CAD assembly generator on the command line (tests/support/cad_assembly.h)
add_executable(make_cad_assembly tools/make_cad_assembly.cpp)
target_link_libraries(make_cad_assembly PRIVATE luz_test_support)
add_executable(compare_images tools/compare_images.cpp)
target_link_libraries(compare_images PRIVATE luz_core)
