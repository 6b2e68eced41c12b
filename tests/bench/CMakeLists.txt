# sss-bench: its metrics, reference cache and sweep table on their own, and the quick sweep run as
# a program (lavapipe, validation layers on, every expected row present and finite).
add_executable(bench_tests test_bench_units.cpp test_bench_quick.cpp)
target_link_libraries(bench_tests PRIVATE sss_bench_core GTest::gtest_main)
target_compile_definitions(bench_tests PRIVATE
  SSS_BENCH="$<TARGET_FILE:sss-bench>"
  SKIN_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(bench_tests sss-bench)
gtest_discover_tests(bench_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
