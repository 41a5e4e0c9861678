# skelnav_module(NAME DEPS dep...): one module = one folder src/skelnav/NAME = one
# static library skelnav_NAME built from that folder's .cpp files.
function(skelnav_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/skelnav/${name}/*.cpp)
  if(NOT sources)
    # A module of headers only (or not yet written): an interface library.
    add_library(skelnav_${name} INTERFACE)
    target_include_directories(skelnav_${name} INTERFACE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(skelnav_${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(skelnav_${name} STATIC ${sources})
  target_include_directories(skelnav_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(skelnav_${name} PRIVATE ${SKELNAV_WARNINGS})
  target_link_libraries(skelnav_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(skelnav_${name} PROPERTIES LINKER_LANGUAGE CXX POSITION_INDEPENDENT_CODE ON)
endfunction()

# skelnav_test_suite(MODULE DEPS dep...): tests/MODULE/*_test.cpp -> one GoogleTest
# executable tests_MODULE, registered with CTest test by test.
function(skelnav_test_suite module)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${module}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(tests_${module} ${sources})
  target_include_directories(tests_${module} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_options(tests_${module} PRIVATE ${SKELNAV_WARNINGS})
  target_link_libraries(tests_${module} PRIVATE ${ARG_DEPS} skelnav_testing GTest::gtest GTest::gtest_main)
  target_compile_definitions(tests_${module} PRIVATE
    SKELNAV_SHARED_DATA_DIR="${SKELNAV_SHARED_DATA_DIR}"
    SKELNAV_CLI="$<TARGET_FILE:skelnav>")
  add_dependencies(tests_${module} skelnav)
  gtest_discover_tests(tests_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()
