# lod-table: measures method auto's error table (src/render/lod.cpp) on the GPU.
add_executable(lod-table main.cpp)
target_link_libraries(lod-table PRIVATE render reference CLI11::CLI11)
