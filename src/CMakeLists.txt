# Modules in dependency order: core <- io, segment, distance, phantom <- skeleton
# <- camera <- render <- apps.
skelnav_module(core DEPS OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

find_package(BZip2 REQUIRED)  # NRRD "encoding: bzip2"
# libdeflate: inflates the pieces of the gzip members skelnav writes (less CPU than zlib: docs/formats.md).
# ISA-L's igzip (libisal): deflates the pieces skelnav writes (a fraction of zlib's CPU, io/slab_payload.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(LIBISAL REQUIRED IMPORTED_TARGET libisal)
skelnav_module(io DEPS skelnav_core nlohmann_json::nlohmann_json PNG::PNG)
target_link_libraries(skelnav_io PRIVATE ${ITK_LIBRARIES} ZLIB::ZLIB BZip2::BZip2 PkgConfig::LIBDEFLATE PkgConfig::LIBISAL gdcmMSFF)
target_include_directories(skelnav_io SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${GDCM_INCLUDE_DIRS})

skelnav_module(segment DEPS skelnav_core)
skelnav_module(distance DEPS skelnav_core)
skelnav_module(phantom DEPS skelnav_core)
skelnav_module(skeleton DEPS skelnav_distance)
skelnav_module(camera DEPS skelnav_skeleton nlohmann_json::nlohmann_json)
skelnav_module(render DEPS skelnav_camera skelnav_io)
# The ray caster's square roots need not set errno, nor its float operations keep the
# exceptions they could raise (nothing reads either): square roots inline without an errno path,
# and float code free to be if-converted. The same frames, about 2% less time one thread.
target_compile_options(skelnav_render PRIVATE -fno-math-errno -fno-trapping-math)
