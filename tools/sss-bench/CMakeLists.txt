# sss-bench: error against run time, GPU settings against the CPU references (benchmark tool;
# its quick sweep is a test in tests/bench/).
# The pieces the tests check on their own (metrics, cache, sweep table) form a library.
add_library(sss_bench_core STATIC metrics.cpp reference_cache.cpp sweep.cpp)
target_include_directories(sss_bench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sss_bench_core PUBLIC render reference)
add_executable(sss-bench main.cpp)
target_link_libraries(sss-bench PRIVATE sss_bench_core CLI11::CLI11)

# Cached reference frames are keyed by the sources that compute them: CMake re-runs when one of
# them changes, and the new hash makes older cache files miss.
file(GLOB SSS_BENCH_REFERENCE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/reference/*.cpp ${CMAKE_SOURCE_DIR}/src/reference/*.h
     ${CMAKE_SOURCE_DIR}/src/sss/*.cpp ${CMAKE_SOURCE_DIR}/src/sss/*.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SSS_BENCH_REFERENCE_SOURCES})
set(_sss_bench_hashes "")
foreach(f IN LISTS SSS_BENCH_REFERENCE_SOURCES)
  file(SHA256 ${f} _h)
  string(APPEND _sss_bench_hashes "${_h}")
endforeach()
string(SHA256 SSS_REFERENCE_SOURCE_HASH "${_sss_bench_hashes}")

target_compile_definitions(sss_bench_core PRIVATE SSS_REFERENCE_SOURCE_HASH="${SSS_REFERENCE_SOURCE_HASH}")
target_compile_definitions(sss-bench PRIVATE
  SSS_BENCH_ASSETS="${SKIN_SOURCE_ASSETS}"
  SSS_BENCH_SHARED_DIR="${SKIN_SHARED_DIR}"
  SSS_BENCH_PYTHON="${SKIN_PYTHON}"
  SSS_BENCH_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_bench.py"
  SSS_BENCH_DEFAULT_CACHE="${CMAKE_BINARY_DIR}/reference-cache")
