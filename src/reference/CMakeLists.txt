# CPU ground truth (no Vulkan): exact ray casting with Embree 3, parallel with TBB. Every source
# file of src/reference/ belongs here.
file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(reference STATIC ${REFERENCE_SOURCES})
target_include_directories(reference PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(reference PUBLIC scene sss embree TBB::tbb glm::glm nlohmann_json::nlohmann_json)
