# sss-reference: the CPU ground truth (Embree + TBB, no Vulkan).
add_executable(sss-reference main.cpp)
target_link_libraries(sss-reference PRIVATE reference CLI11::CLI11)
