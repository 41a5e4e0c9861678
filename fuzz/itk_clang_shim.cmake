# Debian's ITK 5.2 headers know the compiler they were built with (GCC) only: under clang,
# itk_compiler_detection.h stops with "Unsupported compiler". The fuzz build (clang, for
# libFuzzer) force-includes a copy generated here, in the build folder, from the installed
# header: clang takes GCC's branch, and GCC's feature table is read as GCC 12's (the C++20
# features clang 14 has). Nothing of ITK's is kept in the repository.
#   skelnav_itk_clang_shim(OUT_VAR): the header to pass to -include.
function(skelnav_itk_clang_shim out_var)
  find_file(SKELNAV_ITK_DETECTION itk_compiler_detection.h PATHS ${ITK_INCLUDE_DIRS} NO_DEFAULT_PATH)
  find_file(SKELNAV_ITK_GNU_INFO compilers/ITK_COMPILER_INFO_GNU_CXX.h PATHS ${ITK_INCLUDE_DIRS} NO_DEFAULT_PATH)
  if(NOT SKELNAV_ITK_DETECTION OR NOT SKELNAV_ITK_GNU_INFO)
    message(FATAL_ERROR "fuzz build: ITK's itk_compiler_detection.h not found in ${ITK_INCLUDE_DIRS}")
  endif()
  set(dir ${CMAKE_BINARY_DIR}/itk-clang-shim)
  file(READ ${SKELNAV_ITK_GNU_INFO} info)
  string(REPLACE "(__GNUC__ * 100 + __GNUC_MINOR__)" "1202" info "${info}")
  # (written only when it changes: it is force-included into every file, so a new time stamp
  # on each configure would rebuild everything)
  file(WRITE ${dir}/ITK_COMPILER_INFO_GNU_CXX.h.new "${info}")
  file(COPY_FILE ${dir}/ITK_COMPILER_INFO_GNU_CXX.h.new ${dir}/ITK_COMPILER_INFO_GNU_CXX.h ONLY_IF_DIFFERENT)
  file(READ ${SKELNAV_ITK_DETECTION} detection)
  string(REPLACE "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\""
                 "#  if ITK_COMPILER_IS_GNU || ITK_COMPILER_IS_Clang\n\n#    include \"${dir}/ITK_COMPILER_INFO_GNU_CXX.h\""
                 patched "${detection}")
  if(patched STREQUAL detection)
    message(FATAL_ERROR "fuzz build: ${SKELNAV_ITK_DETECTION} is not the ITK 5.2 header this shim knows")
  endif()
  file(WRITE ${dir}/itk_compiler_detection.h.new "${patched}")
  file(COPY_FILE ${dir}/itk_compiler_detection.h.new ${dir}/itk_compiler_detection.h ONLY_IF_DIFFERENT)
  set(${out_var} ${dir}/itk_compiler_detection.h PARENT_SCOPE)
endfunction()
