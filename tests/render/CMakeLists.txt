include(${CMAKE_CURRENT_SOURCE_DIR}/scene_tests.cmake)
