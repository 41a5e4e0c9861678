# Google Benchmark micro-benchmarks of the hot loops (bench/micro/*.cpp -> skelnav-micro-bench).
# The side-by-side comparisons with peers are scripts run by `make bench` (bench/run.sh).
find_package(benchmark QUIET)
file(GLOB micro_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*.cpp)
if(benchmark_FOUND AND micro_sources)
  add_executable(skelnav-micro-bench ${micro_sources})
  target_compile_options(skelnav-micro-bench PRIVATE ${SKELNAV_WARNINGS})
  # (zlib and ISA-L for codec_bench.cpp's comparison of the two)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(BENCH_LIBISAL REQUIRED IMPORTED_TARGET libisal)
  target_link_libraries(skelnav-micro-bench PRIVATE skelnav_skeleton skelnav_phantom skelnav_segment skelnav_render
                        skelnav_io ZLIB::ZLIB PkgConfig::BENCH_LIBISAL benchmark::benchmark benchmark::benchmark_main)
endif()

# Stage timings + peak memory on the paper-scale case and the scaling series, as JSON
# for bench/run.sh (`make bench`).
add_executable(skelnav-bench-stages ${CMAKE_CURRENT_SOURCE_DIR}/skelnav_bench_stages.cpp)
target_compile_options(skelnav-bench-stages PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav-bench-stages PRIVATE skelnav_skeleton skelnav_segment skelnav_phantom skelnav_io
                      CLI11::CLI11 nlohmann_json::nlohmann_json)

# Accuracy against the phantoms' analytic truth (bench/accuracy/run.sh -> docs/accuracy.md).
add_executable(skelnav-accuracy ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/skelnav_accuracy.cpp)
target_compile_options(skelnav-accuracy PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav-accuracy PRIVATE skelnav_skeleton skelnav_phantom skelnav_io nlohmann_json::nlohmann_json)

# Ray-casting frames per second against VTK on the same scene (bench/render/run.sh).
add_executable(skelnav-render-bench ${CMAKE_CURRENT_SOURCE_DIR}/render/render_bench.cpp)
target_compile_options(skelnav-render-bench PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav-render-bench PRIVATE skelnav_render skelnav_skeleton skelnav_segment skelnav_phantom
                      skelnav_io nlohmann_json::nlohmann_json)

# Centerline offsets from the axis of bent-tube phantoms, per edge cost (docs/accuracy.md).
add_executable(skelnav-centerline-offsets ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/centerline_offsets.cpp)
target_compile_options(skelnav-centerline-offsets PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav-centerline-offsets PRIVATE skelnav_skeleton skelnav_phantom nlohmann_json::nlohmann_json)

# Branch tips of the skeleton on hard phantoms (noise, bulges, pockets; issue 25).
add_executable(skelnav-branch-accuracy ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/branch_accuracy.cpp)
target_compile_options(skelnav-branch-accuracy PRIVATE ${SKELNAV_WARNINGS})
target_link_libraries(skelnav-branch-accuracy PRIVATE skelnav_skeleton skelnav_phantom skelnav_io
                      nlohmann_json::nlohmann_json)
