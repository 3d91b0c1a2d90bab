# luz_core: every module of the program as one static library (tests link it); luz: main.cpp.
file(GLOB_RECURSE LUZ_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vk/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/radiosity/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/view/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/raytrace/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pathtrace/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp)

add_library(luz_core STATIC ${LUZ_CORE_SOURCES})
target_include_directories(luz_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(luz_core PUBLIC
  luz::vulkan luz::glm luz::tinygltf luz::stb luz::openexr luz::tbb luz::window luz_shader_headers)
target_compile_options(luz_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
target_compile_definitions(luz_core PUBLIC LUZ_VERSION="${PROJECT_VERSION}"
  LUZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(LUZ_PCH)
  target_precompile_headers(luz_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/precompiled.h)
endif()

add_executable(luz main.cpp)
if(LUZ_SANITIZE)
  target_sources(luz PRIVATE sanitizer_options.cpp)
endif()
target_link_libraries(luz PRIVATE luz_core)
target_compile_options(luz PRIVATE -Wall -Wextra)
set_target_properties(luz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
