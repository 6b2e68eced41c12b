# libFuzzer targets (configured with -DSKIN_FUZZ=ON and clang; run by tools/fuzz.sh) and the seed
# corpus writer. Each target links the library it fuzzes and nothing with Vulkan.
foreach(target scene profile layers gltf)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE scene)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz-seeds make_seeds.cpp)
target_link_libraries(fuzz-seeds PRIVATE scene)
