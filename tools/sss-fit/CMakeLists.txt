# sss-fit: the offline profile tool (physics only, no Vulkan).
add_executable(sss-fit main.cpp)
target_link_libraries(sss-fit PRIVATE sss render_plan CLI11::CLI11)  # render_plan: no Vulkan
# The --plot helper (python3 + matplotlib) is called from the source tree.
target_compile_definitions(sss-fit PRIVATE SSS_FIT_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_profile.py"
                                           SSS_FIT_PYTHON="${SKIN_PYTHON}"
                                           SSS_FIT_BENCH_JSON="${CMAKE_SOURCE_DIR}/docs/bench-render.json")
