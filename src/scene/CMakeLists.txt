# Scene library: scene JSON, glTF meshes, textures, procedural meshes, mesh statistics, image files.
# CPU only (no Vulkan), so the GPU renderer and the CPU reference read the very same scene.
file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# assets/scenes/*.json and assets/profiles/*.json compiled in, so default_scene() needs no files.
file(GLOB SCENE_EMBEDDED_FILES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/assets/scenes/*.json ${CMAKE_SOURCE_DIR}/assets/profiles/*.json)
set(SCENE_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets_data.cpp)
add_custom_command(
  OUTPUT ${SCENE_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DASSET_ROOT=${CMAKE_SOURCE_DIR}/assets
          "-DFILES=${SCENE_EMBEDDED_FILES}" -DOUT=${SCENE_EMBEDDED_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${SCENE_EMBEDDED_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding scene and profile JSON"
  VERBATIM)

# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV's headers are not
# installed, which CMake rejects; OIIO's own headers do not need it.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_includes)
  list(FILTER _oiio_includes EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_includes}")
endif()

add_library(scene STATIC ${SCENE_SOURCES} ${SCENE_EMBEDDED_CPP})
target_include_directories(scene PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(scene PUBLIC sss glm::glm nlohmann_json::nlohmann_json
                      OpenImageIO::OpenImageIO PNG::PNG TinyGLTF::TinyGLTF)
target_compile_definitions(scene PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)
