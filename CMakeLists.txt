cmake_minimum_required(VERSION 3.25)
project(skin_sss LANGUAGES C CXX VERSION 0.1)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Hardening builds (README "Hardening"), each in a build directory of its own:
#   SKIN_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer over everything (tools/test.sh --sanitize,
#                  build-sanitize/); any UB report aborts the process, so a test with one fails.
#   SKIN_FUZZ:     the same sanitizers plus libFuzzer coverage, and the fuzz targets of tests/fuzz
#                  (clang only; tools/fuzz.sh, build-fuzz/).
option(SKIN_SANITIZE "build with -fsanitize=address,undefined" OFF)
option(SKIN_FUZZ "build the libFuzzer targets (clang)" OFF)
if(SKIN_SANITIZE OR SKIN_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SKIN_SANITIZE)
  # Keeps the Vulkan driver and layer mapped until exit, for LeakSanitizer (tools/sanitize/keep_loaded.c).
  add_library(skin_keep_loaded SHARED tools/sanitize/keep_loaded.c)
  set_target_properties(skin_keep_loaded PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_compile_options(skin_keep_loaded PRIVATE -fno-sanitize=all)
  target_link_options(skin_keep_loaded PRIVATE -fno-sanitize=all)
  target_link_libraries(skin_keep_loaded PRIVATE ${CMAKE_DL_LIBS})
endif()
if(SKIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKIN_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Vulkan REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(PNG REQUIRED)            # PNG textures are decoded by libpng itself (src/scene/image_io.cpp)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
find_package(glfw3 CONFIG)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_package(Threads REQUIRED)
# Debian's interpreter first: python3-matplotlib (installed by tools/setup.sh) belongs to it, and a
# python3 earlier on PATH (pyenv, venv) may lack it.
find_program(SKIN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SKIN_PYTHON)
  find_program(SKIN_PYTHON NAMES python3 REQUIRED)
endif()

# Source and asset locations baked into tests and tools (never into library behaviour).
set(SKIN_SOURCE_ASSETS ${CMAKE_SOURCE_DIR}/assets)
set(SKIN_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared)

add_subdirectory(src/sss)      # physics: no Vulkan
add_subdirectory(src/scene)    # scene, meshes, images: no Vulkan
add_subdirectory(shaders)      # GLSL -> SPIR-V headers at build time
add_subdirectory(src/gpu)      # thin Vulkan layer
add_subdirectory(src/render)   # frame plan, passes
add_subdirectory(src/reference) # CPU ground truth: Embree + TBB, no Vulkan
add_subdirectory(src/apps)     # skin-capture (and later skin-view)
add_subdirectory(tools)        # sss-fit, make-assets

enable_testing()
add_subdirectory(tests)
