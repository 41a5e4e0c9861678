# skelnav-view: the interactive navigator (SDL2 + OpenGL 3.3 core + Dear ImGui 1.86 from Debian).
#   skelnav_viewer_core  everything testable without a window: scene loading, input mapping and
#                        script replay, slices, overview, findings, images (no SDL, no GL)
#   skelnav-view         the SDL/GL/ImGui glue (app_sdl.cpp) + main.cpp, in build/bin
#   skelnav_viewer_testing  what tests/viewer links: the core, the path of the binary, and a
#                        build dependency on it (interface-library dependencies are transitive)
find_package(SDL2 REQUIRED)
find_package(OpenGL REQUIRED)

set(viewer_imgui_backends /usr/share/doc/libimgui-dev/examples/backends)

add_library(skelnav_viewer_core STATIC
  scene.cpp input.cpp script.cpp slices.cpp overview.cpp findings.cpp navigator.cpp region_choice.cpp tour.cpp
  workflow.cpp
  ${CMAKE_SOURCE_DIR}/apps/skelnav/region_options.cpp ${CMAKE_SOURCE_DIR}/apps/skelnav/cli_common.cpp
  ${CMAKE_SOURCE_DIR}/apps/skelnav/transfer_options.cpp ${CMAKE_SOURCE_DIR}/apps/skelnav/skeleton_source.cpp)
# Reading *.skel.json is io's work (skeleton_json.cpp); until it lands --skeleton is refused.
if(EXISTS ${CMAKE_SOURCE_DIR}/src/skelnav/io/skeleton_json.cpp)
  target_compile_definitions(skelnav_viewer_core PRIVATE SKELNAV_VIEWER_HAS_SKELETON_JSON=1)
endif()
target_include_directories(skelnav_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/apps)
target_compile_options(skelnav_viewer_core PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav_viewer_core PUBLIC skelnav_io skelnav_segment skelnav_distance skelnav_skeleton
                      skelnav_camera skelnav_render CLI11::CLI11 nlohmann_json::nlohmann_json PNG::PNG)

add_executable(skelnav-view main.cpp app_sdl.cpp panels.cpp
  ${viewer_imgui_backends}/imgui_impl_sdl.cpp ${viewer_imgui_backends}/imgui_impl_opengl3.cpp)
set_source_files_properties(main.cpp app_sdl.cpp panels.cpp PROPERTIES COMPILE_OPTIONS "${SKELNAV_WARNINGS}")
target_include_directories(skelnav-view SYSTEM PRIVATE /usr/include/imgui /usr/include/imgui/backends
                           ${SDL2_INCLUDE_DIRS})
target_link_libraries(skelnav-view PRIVATE skelnav_viewer_core ${SDL2_LIBRARIES} OpenGL::GL imgui stb ${CMAKE_DL_LIBS})

add_library(skelnav_viewer_testing INTERFACE)
target_link_libraries(skelnav_viewer_testing INTERFACE skelnav_viewer_core)
target_compile_definitions(skelnav_viewer_testing INTERFACE SKELNAV_VIEWER="$<TARGET_FILE:skelnav-view>")
add_dependencies(skelnav_viewer_testing skelnav-view)
