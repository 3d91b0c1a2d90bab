# GLSL -> SPIR-V with glslangValidator, embedded into the binary as C arrays so luz never
# looks for shader files at run time. Nothing is written into the source tree.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(LUZ_SHADER_SOURCES
  gouraud.vert
  gouraud.frag
  gouraud_textured.vert
  gouraud_textured.frag
  hemicube.vert
  hemicube.frag
  hemicube_reduce.comp
  hemicube_setup.comp
  hemicube_compact.comp
  hemicube_visibility.comp
  hemicube_specular.comp
  jacobi.comp
  matrix_row_sums.comp
  progressive_select.comp
  progressive_distribute.comp
  progressive_factor.comp
  progressive_factors.comp
  shot_balance.comp
  progressive_shoot.comp
  progressive_element_distribute.comp
  progressive_element_gather.comp
  matrix_column.comp
  hemicube_shooter.comp
  hemicube_cache.comp
  raw_raster.vert
  raw_raster.frag
  view_wire.frag
  view_present.vert
  view_present.frag
  view_rays.comp
  view_ray_composite.comp
  view_sample_sum.comp
  element_jacobi.comp
  element_patch_mean.comp
)
# Extra builds of one source with a preprocessor define: "source;identifier;DEFINE".
set(LUZ_SHADER_VARIANTS
  "jacobi.comp;jacobi_f64_comp;LUZ_F64"
  "jacobi.comp;jacobi_fixed_comp;LUZ_FIXED_F"
  "jacobi.comp;jacobi_fixed_f64_comp;LUZ_FIXED_F64"
  "progressive_select.comp;progressive_select_f64_comp;LUZ_F64"
  "progressive_distribute.comp;progressive_distribute_f64_comp;LUZ_F64"
  "progressive_shoot.comp;progressive_shoot_f64_comp;LUZ_F64"
  "progressive_element_distribute.comp;progressive_element_distribute_f64_comp;LUZ_F64"
  "progressive_element_gather.comp;progressive_element_gather_f64_comp;LUZ_F64"
  "element_jacobi.comp;element_jacobi_f64_comp;LUZ_F64"
  "element_patch_mean.comp;element_patch_mean_f64_comp;LUZ_F64"
  "hemicube_setup.comp;hemicube_setup_lists_comp;LUZ_WORK_LISTS"
  "hemicube_visibility.comp;hemicube_visibility_int64_comp;LUZ_INT64_ATOMICS"
  "hemicube_reduce.comp;hemicube_reduce_visibility_comp;LUZ_VISIBILITY"
  "whitted.comp;whitted_bvh_comp;LUZ_ACCEL_BVH"
  "whitted.comp;whitted_grid_comp;LUZ_ACCEL_GRID"
  "whitted.comp;whitted_none_comp;LUZ_ACCEL_NONE"
  "whitted.comp;whitted_bvh_direct_comp;LUZ_ACCEL_BVH+LUZ_DIRECT_PIXEL"
  "whitted.comp;whitted_grid_direct_comp;LUZ_ACCEL_GRID+LUZ_DIRECT_PIXEL"
  "whitted.comp;whitted_none_direct_comp;LUZ_ACCEL_NONE+LUZ_DIRECT_PIXEL"
)
file(GLOB LUZ_SHADER_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shared/*.h)

set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${out_dir})
set(generated)
foreach(src ${LUZ_SHADER_SOURCES})
  string(MAKE_C_IDENTIFIER ${src} ident)
  set(out ${out_dir}/${ident}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR}
            --vn spirv_${ident} -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${LUZ_SHADER_HEADERS}
    COMMENT "glslang ${src}"
    VERBATIM)
  list(APPEND generated ${out})
endforeach()
list(LENGTH LUZ_SHADER_VARIANTS variantItems)
math(EXPR variantCount "${variantItems} / 3")
foreach(k RANGE 1 ${variantCount})
  math(EXPR i0 "(${k} - 1) * 3")
  math(EXPR i1 "${i0} + 1")
  math(EXPR i2 "${i0} + 2")
  list(GET LUZ_SHADER_VARIANTS ${i0} src)
  list(GET LUZ_SHADER_VARIANTS ${i1} ident)
  list(GET LUZ_SHADER_VARIANTS ${i2} define)
  # "A+B": several defines for one variant.
  string(REPLACE "+" ";" defineList "${define}")
  set(defineFlags)
  foreach(d ${defineList})
    list(APPEND defineFlags -D${d})
  endforeach()
  set(out ${out_dir}/${ident}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR} ${defineFlags}
            --vn spirv_${ident} -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${LUZ_SHADER_HEADERS}
    COMMENT "glslang ${src} (${define})"
    VERBATIM)
  list(APPEND generated ${out})
endforeach()
add_custom_target(luz_shaders DEPENDS ${generated})

# Headers shared by C++ and GLSL, plus the generated SPIR-V arrays.
add_library(luz_shader_headers INTERFACE)
target_include_directories(luz_shader_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(luz_shader_headers luz_shaders)
