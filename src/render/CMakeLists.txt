# Renderer library: frame plan, passes (the scene it draws is src/scene/). Every source file of src/render/ belongs here.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The frame plan and blur kernels are plain CPU code: a library of their own, so the offline tool
# can report what a profile costs the renderer without linking Vulkan.
set(RENDER_PLAN_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame_plan.cpp ${CMAKE_CURRENT_SOURCE_DIR}/blur_kernel.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/lod.cpp)
list(REMOVE_ITEM RENDER_SOURCES ${RENDER_PLAN_SOURCES})
add_library(render_plan STATIC ${RENDER_PLAN_SOURCES})
target_include_directories(render_plan PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(render_plan PUBLIC scene sss glm::glm nlohmann_json::nlohmann_json)
target_compile_definitions(render_plan PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)

add_library(render STATIC ${RENDER_SOURCES})
target_include_directories(render PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(render PUBLIC render_plan scene sss glm::glm nlohmann_json::nlohmann_json)
if(TARGET gpu)
  target_link_libraries(render PUBLIC gpu)
endif()
if(TARGET spirv_shaders)
  target_link_libraries(render PUBLIC spirv_shaders)
endif()
# Vulkan clip space: depth in [0, 1].
target_compile_definitions(render PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)
