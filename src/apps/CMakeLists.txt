add_executable(skin-capture skin_capture.cpp)
target_link_libraries(skin-capture PRIVATE render CLI11::CLI11)

# skin-view: the desktop viewer (GLFW window, Vulkan swapchain, Dear ImGui panel). Debian's
# libimgui-dev ships the GLFW and Vulkan backends compiled into libimgui.a; its font code needs
# stb_truetype from libstb.
find_library(IMGUI_LIBRARY imgui)
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(STB_LIBRARY stb)
if(TARGET glfw AND IMGUI_LIBRARY AND IMGUI_INCLUDE_DIR AND STB_LIBRARY)
  add_executable(skin-view skin_view.cpp)
  target_include_directories(skin-view PRIVATE ${IMGUI_INCLUDE_DIR})
  target_link_libraries(skin-view PRIVATE render CLI11::CLI11 ${IMGUI_LIBRARY} ${STB_LIBRARY} glfw)
else()
  message(WARNING "skin-view is not built: needs GLFW (libglfw3-dev), Dear ImGui (libimgui-dev) and stb (libstb-dev)")
endif()
