# make-assets: writes the project's procedural meshes as glTF binaries. The build runs it so that
# build/assets/*.glb exist for tests (a glTF made by the project, loaded through tinygltf).
add_executable(make-assets main.cpp)
target_link_libraries(make-assets PRIVATE scene)

set(SKIN_BUILD_ASSETS ${CMAKE_BINARY_DIR}/assets)
set(SKIN_GLB_FILES ${SKIN_BUILD_ASSETS}/bust.glb ${SKIN_BUILD_ASSETS}/slab.glb ${SKIN_BUILD_ASSETS}/sphere.glb)
add_custom_command(
  OUTPUT ${SKIN_GLB_FILES}
  COMMAND make-assets ${SKIN_BUILD_ASSETS}
  DEPENDS make-assets
  COMMENT "Writing procedural meshes to ${SKIN_BUILD_ASSETS}"
  VERBATIM)
add_custom_target(skin_assets ALL DEPENDS ${SKIN_GLB_FILES})
