# Renderer library: scene, assets, frame plan, passes. Every source file of src/render/ belongs here.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The frame plan and blur kernels are plain CPU code: a library of their own, so the offline tool
# can report what a profile costs the renderer without linking Vulkan.
set(RENDER_PLAN_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame_plan.cpp ${CMAKE_CURRENT_SOURCE_DIR}/blur_kernel.cpp)
list(REMOVE_ITEM RENDER_SOURCES ${RENDER_PLAN_SOURCES})
add_library(render_plan STATIC ${RENDER_PLAN_SOURCES})
target_include_directories(render_plan PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(render_plan PUBLIC sss glm::glm nlohmann_json::nlohmann_json)
target_compile_definitions(render_plan PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)

# assets/scenes/*.json and assets/profiles/*.json compiled in, so default_scene() needs no files.
file(GLOB RENDER_EMBEDDED_FILES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/assets/scenes/*.json ${CMAKE_SOURCE_DIR}/assets/profiles/*.json)
set(RENDER_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets_data.cpp)
add_custom_command(
  OUTPUT ${RENDER_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DASSET_ROOT=${CMAKE_SOURCE_DIR}/assets
          "-DFILES=${RENDER_EMBEDDED_FILES}" -DOUT=${RENDER_EMBEDDED_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${RENDER_EMBEDDED_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding scene and profile JSON"
  VERBATIM)

# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV's headers are not
# installed, which CMake rejects; OIIO's own headers do not need it.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_includes)
  list(FILTER _oiio_includes EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_includes}")
endif()

add_library(render STATIC ${RENDER_SOURCES} ${RENDER_EMBEDDED_CPP})
target_include_directories(render PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(render PUBLIC render_plan sss glm::glm nlohmann_json::nlohmann_json
                      OpenImageIO::OpenImageIO TinyGLTF::TinyGLTF)
if(TARGET gpu)
  target_link_libraries(render PUBLIC gpu)
endif()
if(TARGET spirv_shaders)
  target_link_libraries(render PUBLIC spirv_shaders)
endif()
# Vulkan clip space: depth in [0, 1].
target_compile_definitions(render PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)
