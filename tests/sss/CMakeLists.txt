# Physics tests: closed forms, fixed seeds, explicit tolerances. Fast (see docs/physics.md).
file(GLOB SSS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sss_tests ${SSS_TEST_SOURCES})
target_link_libraries(sss_tests PRIVATE sss CLI11::CLI11 GTest::gtest_main)  # CLI11: src/cli/cli.h
target_include_directories(sss_tests PRIVATE ${CMAKE_SOURCE_DIR})  # tests/sss/h_function.h
target_compile_definitions(sss_tests PRIVATE
  SSS_FIT_EXE="$<TARGET_FILE:sss-fit>"
  SSS_ASSETS_DIR="${SKIN_SOURCE_ASSETS}")
add_dependencies(sss_tests sss-fit)
gtest_discover_tests(sss_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
