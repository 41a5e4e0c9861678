# The Python package skelnav: the compiled module _skelnav (pybind11, Debian's pybind11-dev)
# and the pure-Python files, assembled in BUILD/python/skelnav/ so that
#   PYTHONPATH=BUILD/python python3 -c "import skelnav"
# works straight after `make`. `cmake --install BUILD --component python` installs the package
# (SKELNAV_PYTHON_INSTALL_DIR under the prefix; Debian's python3 reads /usr/local/lib/python3.X/dist-packages).
# Debian's python3 (its numpy, dask, networkx: scripts/install-deps.sh), not one earlier on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "skelnav: no Python module (needs python3-dev and pybind11-dev: bash scripts/install-deps.sh)")
  return()
endif()

set(SKELNAV_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/skelnav)
# The CLI's region options (load_scan_and_region) serve skeletonize_file as they serve the CLI.
pybind11_add_module(_skelnav MODULE NO_EXTRAS
  src/module.cpp src/python_context.cpp src/skeleton_call.cpp src/labels_parallel.cpp
  ${CMAKE_SOURCE_DIR}/apps/skelnav/region_options.cpp ${CMAKE_SOURCE_DIR}/apps/skelnav/cli_common.cpp)
target_include_directories(_skelnav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/apps/skelnav)
target_compile_options(_skelnav PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(_skelnav PRIVATE skelnav_io skelnav_segment skelnav_distance skelnav_skeleton skelnav_render
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(_skelnav PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SKELNAV_PYTHON_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

file(GLOB skelnav_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skelnav/*.py)
set(copied)
foreach(f ${skelnav_python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SKELNAV_PYTHON_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${SKELNAV_PYTHON_DIR}/${name} DEPENDS ${f})
  list(APPEND copied ${SKELNAV_PYTHON_DIR}/${name})
endforeach()
add_custom_target(skelnav_python ALL DEPENDS ${copied} _skelnav)

set(SKELNAV_PYTHON_INSTALL_DIR "lib/python3.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install` puts the skelnav package, under the prefix")
install(TARGETS _skelnav LIBRARY DESTINATION ${SKELNAV_PYTHON_INSTALL_DIR}/skelnav COMPONENT python)
install(FILES ${skelnav_python_files} DESTINATION ${SKELNAV_PYTHON_INSTALL_DIR}/skelnav COMPONENT python)

# tests/python: pytest through CTest (make test); the CLI for the point-for-point comparison.
if(SKELNAV_BUILD_TESTS)
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SKELNAV_CLI=$<TARGET_FILE:skelnav>;PYTHONDONTWRITEBYTECODE=1")
endif()
