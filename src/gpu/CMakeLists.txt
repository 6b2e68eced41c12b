# Thin Vulkan layer: no scene or physics knowledge.
file(GLOB GPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gpu STATIC ${GPU_SOURCES})
target_include_directories(gpu PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(gpu PUBLIC Vulkan::Vulkan)
