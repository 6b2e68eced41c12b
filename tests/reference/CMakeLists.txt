# CPU reference tests (src/reference/: Embree + TBB, no Vulkan): diffusion integral, hierarchical
# method, photon tracing, CLI. Every test_*.cpp of this folder belongs to one binary.
file(GLOB REFERENCE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(reference_tests ${REFERENCE_TEST_SOURCES})
target_link_libraries(reference_tests PRIVATE reference GTest::gtest_main)
target_include_directories(reference_tests PRIVATE ${CMAKE_SOURCE_DIR})  # tests/sss/h_function.h
target_compile_definitions(reference_tests PRIVATE
  SSS_REFERENCE="$<TARGET_FILE:sss-reference>"
  SKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(reference_tests sss-reference)
gtest_discover_tests(reference_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
