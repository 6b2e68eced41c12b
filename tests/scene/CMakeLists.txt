# Scene, asset and image I/O tests (CPU only, no Vulkan: links the scene library alone).
file(GLOB SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_scene_*.cpp)
add_executable(scene_tests ${SCENE_TEST_SOURCES})
target_link_libraries(scene_tests PRIVATE scene GTest::gtest_main)
target_compile_definitions(scene_tests PRIVATE
  SKIN_SHARED_DIR="${SKIN_SHARED_DIR}"
  SKIN_SOURCE_ASSETS="${SKIN_SOURCE_ASSETS}"
  SKIN_BUILD_ASSETS="${CMAKE_BINARY_DIR}/assets")
add_dependencies(scene_tests skin_assets)  # build/assets/*.glb made by make-assets
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60)
