include(GoogleTest)
# Each module's tests live in their own folder with their own CMakeLists.txt.
add_subdirectory(sss)
add_subdirectory(scene)
add_subdirectory(bench)    # sss-bench: metrics, cache, sweep table, the quick sweep
add_subdirectory(render)
add_subdirectory(reference)
if(SKIN_FUZZ)
  add_subdirectory(fuzz)   # libFuzzer targets (tools/fuzz.sh)
endif()
