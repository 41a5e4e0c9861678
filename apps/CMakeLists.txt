file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skelnav/*.cpp)
add_executable(skelnav ${cli_sources})
target_compile_options(skelnav PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav PRIVATE skelnav_io skelnav_segment skelnav_distance skelnav_phantom
                      skelnav_skeleton skelnav_camera skelnav_render CLI11::CLI11 nlohmann_json::nlohmann_json)

if(SKELNAV_BUILD_VIEWER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()
