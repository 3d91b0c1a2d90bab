# The Embree anchor of the ray-pass benchmark (docs/ray_pass.md, "Embree anchor"): built only when
# Debian's libembree-dev (Embree 3) is installed. luz itself never needs Embree.
find_package(embree 3 QUIET)
if(embree_FOUND)
  message(STATUS "Embree ${embree_VERSION}: building luz_embree_anchor")
  add_executable(luz_embree_anchor embree_anchor.cpp)
  target_link_libraries(luz_embree_anchor PRIVATE luz_core embree)
  target_compile_options(luz_embree_anchor PRIVATE -Wall -Wextra)
  set_target_properties(luz_embree_anchor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
else()
  message(STATUS "Embree 3 not found (libembree-dev): luz_embree_anchor is not built")
endif()
