# GLSL -> SPIR-V at build time with glslangValidator; each stage becomes a header holding a
# uint32_t array named <file>_<stage>_spv (e.g. blur.frag -> blur_frag_spv). Nothing is committed.
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag)
file(GLOB SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl)
set(SPIRV_DIR ${CMAKE_BINARY_DIR}/generated/shaders)
file(MAKE_DIRECTORY ${SPIRV_DIR})
set(SPIRV_HEADERS)
foreach(src ${SHADER_SOURCES})
  get_filename_component(fname ${src} NAME)
  string(REPLACE "." "_" var ${fname})
  set(out ${SPIRV_DIR}/${fname}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.3 --quiet -I${CMAKE_CURRENT_SOURCE_DIR}
            --vn ${var}_spv -o ${out} ${src}
    DEPENDS ${src} ${SHADER_INCLUDES}
    COMMENT "glslang ${fname}")
  list(APPEND SPIRV_HEADERS ${out})
endforeach()
add_custom_target(spirv_shaders_build DEPENDS ${SPIRV_HEADERS})
add_library(spirv_shaders INTERFACE)
target_include_directories(spirv_shaders INTERFACE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(spirv_shaders spirv_shaders_build)
