add_executable(skin-capture skin_capture.cpp)
target_link_libraries(skin-capture PRIVATE render CLI11::CLI11)
