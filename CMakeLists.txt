cmake_minimum_required(VERSION 3.20)
# C is enabled because Debian's ITK 5.2 CMake config needs it.
project(skelnav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SKELNAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SKELNAV_BUILD_BENCH "Build the micro-benchmarks" ON)
option(SKELNAV_BUILD_VIEWER "Build the SDL2 + OpenGL navigator" ON)
# The libFuzzer targets (scripts/fuzz.sh, `make fuzz`): a clang build of the library with
# AddressSanitizer and UndefinedBehaviorSanitizer, in a build folder of its own.
option(SKELNAV_FUZZ "Build the fuzz targets (needs clang; library instrumented)" OFF)

find_package(OpenMP REQUIRED)
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIOGDCM ITKIONIFTI ITKIONRRD ITKIOMeta
             ITKImageIntensity)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(GDCM REQUIRED)  # (ITK's DICOM IO is built on it; used directly to check pixel data)

# Warnings for our own code only (third-party headers are included as SYSTEM).
set(SKELNAV_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)

# Shared data (real scans) used by tests and benchmarks when present.
set(SKELNAV_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared real scans")

# Region::region_index (every DFB, Dijkstra and ray-casting step) popcounts: use the CPU
# instruction instead of libgcc's software fallback where the target has it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mpopcnt SKELNAV_HAS_MPOPCNT)
if(SKELNAV_HAS_MPOPCNT AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-mpopcnt)
endif()

include(cmake/skelnav_module.cmake)

if(SKELNAV_FUZZ)
  include(fuzz/itk_clang_shim.cmake)
  skelnav_itk_clang_shim(itk_shim)
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:SHELL:-include ${itk_shim}>")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(SKELNAV_FUZZ)
  add_subdirectory(fuzz)
  return()  # (the fuzz build needs only the library and fuzz/)
endif()
add_subdirectory(apps)
if(SKELNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)  # the replay of fuzz/regressions (a test) and the seed writer
if(SKELNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(python)  # the Python package (build/python/skelnav); needs pybind11-dev
