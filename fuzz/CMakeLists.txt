# Fuzzing (issue 28; docs/fuzzing.md). One function per reader in targets/ (targets.hpp).
#   skelnav-fuzz-replay  every target over a folder of inputs (normal build): `make test` runs
#                        it over fuzz/regressions, the inputs of past findings
#   skelnav-fuzz-seeds   writes every target's seed corpus with our phantom and writer code
#   fuzz-<target>        libFuzzer executables, only with -DSKELNAV_FUZZ=ON (clang-14;
#                        scripts/fuzz.sh, `make fuzz`)
#   fuzz-dicom-vs-gdcm   the DICOM walk against GDCM's own reading (dicom_vs_gdcm.cpp)
# (one line: scripts/fuzz.sh reads the list from it)
set(SKELNAV_FUZZ_TARGETS skeleton_json pose camera_script camera_params transfer_function viewer_script findings nrrd nhdr nifti nifti_gz mha mhd dicom)
set(SKELNAV_FUZZ_LIBS skelnav_render skelnav_camera skelnav_io skelnav_phantom skelnav_skeleton
    skelnav_distance skelnav_core)

# The viewer's own files (scripts, findings) are read by apps/viewer code that needs no
# window: those sources, compiled once here, are linked into every fuzz executable.
add_library(skelnav_fuzz_viewer_readers STATIC ${CMAKE_SOURCE_DIR}/apps/viewer/script.cpp
            ${CMAKE_SOURCE_DIR}/apps/viewer/input.cpp ${CMAKE_SOURCE_DIR}/apps/viewer/slices.cpp
            ${CMAKE_SOURCE_DIR}/apps/viewer/findings.cpp)
target_link_libraries(skelnav_fuzz_viewer_readers PUBLIC skelnav_render skelnav_io nlohmann_json::nlohmann_json)
list(APPEND SKELNAV_FUZZ_LIBS skelnav_fuzz_viewer_readers)

set(target_sources "")
foreach(t ${SKELNAV_FUZZ_TARGETS})
  list(APPEND target_sources ${CMAKE_CURRENT_SOURCE_DIR}/targets/${t}.cpp)
endforeach()

add_executable(skelnav-fuzz-replay replay_main.cpp fuzz_target.cpp ${target_sources})
add_executable(skelnav-fuzz-seeds seeds_main.cpp fuzz_target.cpp)
foreach(exe skelnav-fuzz-replay skelnav-fuzz-seeds)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/apps)
  target_link_libraries(${exe} PRIVATE ${SKELNAV_FUZZ_LIBS} nlohmann_json::nlohmann_json)
  target_compile_options(${exe} PRIVATE ${SKELNAV_WARNINGS})
endforeach()

if(SKELNAV_BUILD_TESTS)
  add_test(NAME FuzzRegressions.EveryPastFindingStaysFixed
           COMMAND skelnav-fuzz-replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  set_tests_properties(FuzzRegressions.EveryPastFindingStaysFixed PROPERTIES LABELS fuzz TIMEOUT 300)
endif()

if(SKELNAV_FUZZ)
  foreach(t ${SKELNAV_FUZZ_TARGETS})
    add_executable(fuzz-${t} targets/${t}.cpp fuzz_target.cpp)
    target_include_directories(fuzz-${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/apps)
    target_compile_definitions(fuzz-${t} PRIVATE SKELNAV_FUZZ_ENTRY_POINT)
    target_link_libraries(fuzz-${t} PRIVATE ${SKELNAV_FUZZ_LIBS} nlohmann_json::nlohmann_json)
    target_link_options(fuzz-${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The DICOM walk against GDCM's own reading (dicom_vs_gdcm.cpp; not a reader target).
  add_executable(fuzz-dicom-vs-gdcm dicom_vs_gdcm.cpp fuzz_target.cpp)
  target_include_directories(fuzz-dicom-vs-gdcm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(fuzz-dicom-vs-gdcm SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(fuzz-dicom-vs-gdcm PRIVATE skelnav_io skelnav_core gdcmDSED)
  target_link_options(fuzz-dicom-vs-gdcm PRIVATE -fsanitize=fuzzer)
  add_custom_target(fuzz-all DEPENDS skelnav-fuzz-seeds fuzz-dicom-vs-gdcm)
  foreach(t ${SKELNAV_FUZZ_TARGETS})
    add_dependencies(fuzz-all fuzz-${t})
  endforeach()
endif()
