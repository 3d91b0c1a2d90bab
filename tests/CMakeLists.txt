# One GoogleTest binary per *_test.cpp; every test case is its own ctest entry. Tests that touch
# Vulkan run with the Khronos validation layer on and fail on any validation error
# (LUZ_VALIDATION=1, see app/vk/context.h).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(luz_test_support STATIC support/test_support.cpp)
target_link_libraries(luz_test_support PUBLIC luz_core GTest::gtest)
target_include_directories(luz_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(luz_test_support PUBLIC
  LUZ_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  LUZ_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LUZ_BINARY="$<TARGET_FILE:luz>"
  LUZ_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")

set(LUZ_TEST_ENV
  "LUZ_VALIDATION=1"
  "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}/xdg"
  "VK_LOADER_DEBUG=none")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/xdg ${CMAKE_CURRENT_BINARY_DIR}/tmp)

file(GLOB LUZ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${LUZ_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE luz_test_support GTest::gtest_main)
  add_dependencies(${name} luz)
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "${LUZ_TEST_ENV}" TIMEOUT 600
    DISCOVERY_TIMEOUT 60)
endforeach()
