# Scene, asset and image I/O tests (CPU only, no Vulkan). Included by tests/render/CMakeLists.txt.
file(GLOB RENDER_SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_scene_*.cpp)
add_executable(render_scene_tests ${RENDER_SCENE_TEST_SOURCES})
target_link_libraries(render_scene_tests PRIVATE render GTest::gtest_main)
target_compile_definitions(render_scene_tests PRIVATE
  SKIN_SHARED_DIR="${SKIN_SHARED_DIR}"
  SKIN_SOURCE_ASSETS="${SKIN_SOURCE_ASSETS}"
  SKIN_BUILD_ASSETS="${CMAKE_BINARY_DIR}/assets")
add_dependencies(render_scene_tests skin_assets)  # build/assets/*.glb made by make-assets
gtest_discover_tests(render_scene_tests DISCOVERY_TIMEOUT 60)
