
# GPU tests on lavapipe (or any Vulkan device): every one runs with VK_LAYER_KHRONOS_validation
# and fails on any validation message.
file(GLOB RENDER_GPU_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_render_*.cpp)
add_executable(render_gpu_tests ${RENDER_GPU_TEST_SOURCES})
target_link_libraries(render_gpu_tests PRIVATE render reference GTest::gtest_main)
target_compile_definitions(render_gpu_tests PRIVATE
  SKIN_CAPTURE="$<TARGET_FILE:skin-capture>"
  SKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SKIN_SHARED_DIR="${SKIN_SHARED_DIR}"
  SKIN_BUILD_ASSETS="${CMAKE_BINARY_DIR}/assets"
  SKIN_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(render_gpu_tests skin-capture skin_assets)
gtest_discover_tests(render_gpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# skin-view under Xvfb (test_viewer_*.cpp): a separate binary, built only where skin-view is.
file(GLOB VIEWER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer_*.cpp)
if(TARGET skin-view)
  add_executable(viewer_tests ${VIEWER_TEST_SOURCES})
  target_link_libraries(viewer_tests PRIVATE render viewer_core GTest::gtest_main)
  target_compile_definitions(viewer_tests PRIVATE
    SKIN_VIEW="$<TARGET_FILE:skin-view>"
    SKIN_CAPTURE="$<TARGET_FILE:skin-capture>"
    SKIN_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output")
  add_dependencies(viewer_tests skin-view skin-capture)
  gtest_discover_tests(viewer_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
