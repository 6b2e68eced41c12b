# Physics library: no Vulkan, no windowing. Every source file of src/sss/ belongs here.
file(GLOB SSS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sss STATIC ${SSS_SOURCES})
# ${CMAKE_CURRENT_SOURCE_DIR}/.. is <repo>/src (also when configured from a standalone project).
target_include_directories(sss PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sss PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen TBB::tbb Threads::Threads)
