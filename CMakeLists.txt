cmake_minimum_required(VERSION 3.20)
project(vdbmarch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VDBMARCH_WERROR "Treat warnings as errors" ON)
option(VDBMARCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VDBMARCH_TESTS "Build the GoogleTest suite" ON)
option(VDBMARCH_FUZZ "Build the libFuzzer targets (clang; implies ASan + UBSan), see scripts/fuzz.sh" OFF)

# Debian ships FindOpenVDB.cmake here instead of a config package (toolchain.md).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
# OIIO's exported CMake target drags in OpenCV include dirs; OCIO's has a bogus one.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
# OpenVDB logs through log4cplus (to stdout); we silence it, so we link it directly.
pkg_check_modules(LOG4CPLUS REQUIRED IMPORTED_TARGET log4cplus)
# `info` decodes voxel values itself, without OpenVDB (pipeline/io/openvdb/layout/TreeWalk.h).
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

# Pixels are the same bits on every x86-64 CPU and under any -march: no a·b + c fused
# into one rounding where the target has FMA (core/ExpNeg.h, docs/testing.md).
add_compile_options(-ffp-contract=off)

set(VDBMARCH_WARNINGS -Wall -Wextra)
if(VDBMARCH_WERROR)
  list(APPEND VDBMARCH_WARNINGS -Werror)
endif()
if(VDBMARCH_SANITIZE)
  # GCC 12's -Wmaybe-uninitialized misfires inside libstdc++ (std::regex) under ASan.
  list(APPEND VDBMARCH_WARNINGS -Wno-error=maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VDBMARCH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB_RECURSE VDBMARCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/vdbmarch/*.cpp)
# The SIMD lanes of a camera ray's steps, one file per instruction set (core/Lanes.h): the
# same IEEE operations in every one (-ffp-contract=off above), so the same bits.
set_source_files_properties(src/vdbmarch/core/lanes/LanesAvx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/vdbmarch/core/lanes/LanesAvx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq")
# The volume side (the engine, OpenVDB reading, and the render and info commands on them)
# is the volume module, opened by the commands that read voxels; the rest is the
# executable, whose start-up then loads no OpenVDB (pipeline/modules/VolumeModule.h).
set(_volume_regex "/engine/|/io/nanovdb/(NvdbGrids|NvdbDensity)\\.cpp$|/io/openvdb/(VdbFile|VolumeLoader|GridFields|IsolatedRead|OpenVdbInspect)\\.cpp$|/commands/(RenderCommand|RenderLimits|RenderRun|EngineMessages|SequenceRun)\\.cpp$|/modules/volume/")
set(VDBMARCH_VOLUME_SOURCES ${VDBMARCH_SOURCES})
list(FILTER VDBMARCH_VOLUME_SOURCES INCLUDE REGEX "${_volume_regex}")
# Engine files the front uses too: the option names (the scene's words) and pixel windows
# (--crop, --tile, --skip-existing's check).
list(FILTER VDBMARCH_VOLUME_SOURCES EXCLUDE REGEX "/engine/(Options|film/PixelWindow)\\.cpp$")
# The CIE 1931 table of the blackbody colour (model.md §8), compiled in from its data file
# (data/cie/PROVENANCE.md): engine/medium/Cie1931.h.
file(STRINGS data/cie/cie1931_2deg_5nm.csv _cie_lines REGEX "^[0-9]")
set(VDBMARCH_CIE_ROWS "")
foreach(_l IN LISTS _cie_lines)
  string(APPEND VDBMARCH_CIE_ROWS "    {${_l}},\n")
endforeach()
list(LENGTH _cie_lines VDBMARCH_CIE_COUNT)
if(NOT VDBMARCH_CIE_COUNT EQUAL 95)
  message(FATAL_ERROR "data/cie/cie1931_2deg_5nm.csv: expected 95 rows (360-830 nm), found ${VDBMARCH_CIE_COUNT}")
endif()
configure_file(src/vdbmarch/engine/medium/Cie1931Table.cpp.in ${CMAKE_BINARY_DIR}/generated/Cie1931Table.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/cie/cie1931_2deg_5nm.csv)
list(APPEND VDBMARCH_VOLUME_SOURCES ${CMAKE_BINARY_DIR}/generated/Cie1931Table.cpp)
set(VDBMARCH_FRONT_SOURCES ${VDBMARCH_SOURCES})
list(REMOVE_ITEM VDBMARCH_FRONT_SOURCES ${VDBMARCH_VOLUME_SOURCES})
# The preview module is its own shared object (pipeline/io/preview/module/PreviewModuleApi.h).
list(FILTER VDBMARCH_FRONT_SOURCES EXCLUDE REGEX "/io/preview/module/")

# OpenVDB's Grid and Tree classes instantiated once, a file per type Grids.h lists
# (core/openvdb/Grids.h says why). -O1: it is OpenVDB's I/O and topology code, not the
# render's hot path, and at -O3 the eight types took 208 s to compile. No sanitizers in
# the ASan build (it checks our code; libopenvdb itself is not instrumented either), but
# the fuzz build keeps them: its layout target exists to run OpenVDB's tree readers under
# ASan on every input the pre-read accepts (docs/robustness.md).
file(READ src/vdbmarch/core/openvdb/Grids.h _grids_h)
string(REGEX MATCHALL "VDBMARCH_LINKED_GRID\\(openvdb::[A-Za-z0-9]+Grid\\)" _grid_entries "${_grids_h}")
set(_grid_sources "")
foreach(_entry IN LISTS _grid_entries)
  string(REGEX REPLACE "VDBMARCH_LINKED_GRID\\(openvdb::([A-Za-z0-9]+)\\)" "\\1" _name "${_entry}")
  set(VDBMARCH_GRID openvdb::${_name})
  configure_file(src/vdbmarch/core/openvdb/GridInstance.cpp.in ${CMAKE_BINARY_DIR}/openvdb_grids/${_name}.cpp @ONLY)
  list(APPEND _grid_sources ${CMAKE_BINARY_DIR}/openvdb_grids/${_name}.cpp)
endforeach()
if(NOT _grid_sources)
  message(FATAL_ERROR "no grid types found in src/vdbmarch/core/openvdb/Grids.h")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/vdbmarch/core/openvdb/Grids.h)
# The same flags in every build but the fuzz one, so the sanitizer build of scripts/test.sh
# links the release build's archive (VDBMARCH_PREBUILT_GRIDS) instead of compiling the
# eight types again (≈ 140 s on two cores).
set(VDBMARCH_PREBUILT_GRIDS "" CACHE FILEPATH "an already built libvdbmarch_openvdb_grids.a of this source tree")
if(VDBMARCH_PREBUILT_GRIDS AND NOT VDBMARCH_FUZZ)
  add_library(vdbmarch_openvdb_grids STATIC IMPORTED)
  set_target_properties(vdbmarch_openvdb_grids PROPERTIES IMPORTED_LOCATION ${VDBMARCH_PREBUILT_GRIDS})
  target_link_libraries(vdbmarch_openvdb_grids INTERFACE OpenVDB::openvdb)
else()
  add_library(vdbmarch_openvdb_grids STATIC ${_grid_sources})
  set_target_properties(vdbmarch_openvdb_grids PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(vdbmarch_openvdb_grids PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(vdbmarch_openvdb_grids PRIVATE -O1)
  if(NOT VDBMARCH_FUZZ)
    target_compile_options(vdbmarch_openvdb_grids PRIVATE -fno-sanitize=all)
  endif()
  target_link_libraries(vdbmarch_openvdb_grids PUBLIC OpenVDB::openvdb)
endif()

# Compiled once: the objects go into the executable (front), the volume module, and the
# static library the tests and benchmarks link (both).
get_target_property(_ovdb_inc OpenVDB::openvdb INTERFACE_INCLUDE_DIRECTORIES)
foreach(_part front volume)
  set(_t vdbmarch_${_part}_objects)
  string(TOUPPER ${_part} _upper)
  add_library(${_t} OBJECT ${VDBMARCH_${_upper}_SOURCES})
  target_include_directories(${_t} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  # OpenVDB headers warn under -Wextra; mark them as system headers.
  target_include_directories(${_t} SYSTEM PRIVATE ${_ovdb_inc})
  target_compile_options(${_t} PRIVATE ${VDBMARCH_WARNINGS})
  target_compile_definitions(${_t} PUBLIC VDBMARCH_VERSION="${PROJECT_VERSION}")
  target_link_libraries(${_t} PUBLIC fmt::fmt nlohmann_json::nlohmann_json TBB::tbb PkgConfig::OPENEXR ${CMAKE_DL_LIBS})
endforeach()
target_link_libraries(vdbmarch_front_objects PUBLIC PkgConfig::BLOSC ZLIB::ZLIB)
# A module's code: position independent, and calls inside it bound inside it (the
# compiler may inline across its functions as it does in an executable).
set_target_properties(vdbmarch_volume_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vdbmarch_volume_objects PRIVATE -fno-semantic-interposition)
target_link_libraries(vdbmarch_volume_objects PUBLIC OpenVDB::openvdb PkgConfig::LOG4CPLUS)

add_library(vdbmarch_lib STATIC $<TARGET_OBJECTS:vdbmarch_front_objects> $<TARGET_OBJECTS:vdbmarch_volume_objects>)
target_include_directories(vdbmarch_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(vdbmarch_lib PUBLIC VDBMARCH_VERSION="${PROJECT_VERSION}")
# The bundled OCIO config is found relative to the executable (Preview.h), never by a
# compiled-in path: here in the build tree, and under any prefix once installed.
configure_file(data/ocio/config.ocio ${CMAKE_BINARY_DIR}/share/vdbmarch/ocio/config.ocio COPYONLY)
# EXR through OpenEXR itself; OCIO and OpenImageIO (some 260 shared libraries) only in the
# preview module, loaded when a preview is asked for: start-up stays in milliseconds.
target_link_libraries(vdbmarch_lib
  PUBLIC fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE vdbmarch_openvdb_grids OpenVDB::openvdb TBB::tbb PkgConfig::OPENEXR PkgConfig::LOG4CPLUS
          PkgConfig::BLOSC ZLIB::ZLIB ${CMAKE_DL_LIBS})

# The volume module: its undefined symbols are the executable's (ENABLE_EXPORTS below).
add_library(vdbmarch_volume MODULE $<TARGET_OBJECTS:vdbmarch_volume_objects>)
set_target_properties(vdbmarch_volume PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/vdbmarch)
target_link_libraries(vdbmarch_volume PRIVATE vdbmarch_openvdb_grids OpenVDB::openvdb TBB::tbb PkgConfig::LOG4CPLUS)
target_link_options(vdbmarch_volume PRIVATE -Wl,-Bsymbolic-functions)

add_library(vdbmarch_preview MODULE src/vdbmarch/pipeline/io/preview/module/OcioPreview.cpp)
set_target_properties(vdbmarch_preview PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/vdbmarch)
target_include_directories(vdbmarch_preview PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(vdbmarch_preview PRIVATE ${VDBMARCH_WARNINGS})
target_compile_definitions(vdbmarch_preview PRIVATE VDBMARCH_VERSION="${PROJECT_VERSION}")
target_link_libraries(vdbmarch_preview PRIVATE PkgConfig::OIIO PkgConfig::OCIO)

file(GLOB VDBMARCH_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/vdbmarch/*.cpp)
add_executable(vdbmarch ${VDBMARCH_CLI_SOURCES})
target_compile_options(vdbmarch PRIVATE ${VDBMARCH_WARNINGS})
# Every front object, exported: the volume module resolves to them (one copy of each).
target_link_libraries(vdbmarch PRIVATE vdbmarch_front_objects CLI11::CLI11)
set_target_properties(vdbmarch PROPERTIES ENABLE_EXPORTS ON)
# CLI11 is header-only and heavy: its subcommand files parse it once.
target_precompile_headers(vdbmarch PRIVATE <CLI/CLI.hpp>)
add_dependencies(vdbmarch vdbmarch_preview vdbmarch_volume)
if(VDBMARCH_SANITIZE)
  # The sanitizer build runs the in-process tests only (tests/CMakeLists.txt): the CLI's
  # binary and modules are built there only when something asks for them (VDBMARCH_CLI_TESTS=ON).
  set_target_properties(vdbmarch vdbmarch_volume PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

add_executable(vdbmarch_make_sample tools/make_sample/main.cpp)
target_compile_options(vdbmarch_make_sample PRIVATE ${VDBMARCH_WARNINGS})
target_include_directories(vdbmarch_make_sample PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(vdbmarch_make_sample SYSTEM PRIVATE ${_ovdb_inc})
target_link_libraries(vdbmarch_make_sample PRIVATE vdbmarch_openvdb_grids OpenVDB::openvdb TBB::tbb)

include(GNUInstallDirs)
install(TARGETS vdbmarch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Found as <bin>/../lib/vdbmarch (Preview.h), so the folder is fixed, not the multiarch libdir.
install(TARGETS vdbmarch_preview vdbmarch_volume LIBRARY DESTINATION lib/vdbmarch)
install(FILES data/ocio/config.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/vdbmarch/ocio)
install(FILES README.md docs/cli.md docs/scene.md docs/model.md docs/pipeline.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cpack -G DEB` in the build folder: a package a farm node installs with
# `apt install ./vdbmarch_*.deb`; dpkg-shlibdeps names the library packages it needs.
set(CPACK_PACKAGE_NAME vdbmarch)
set(CPACK_PACKAGE_VENDOR "vdbmarch")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "physically based single-scattering renderer for OpenVDB fog volumes")
set(CPACK_PACKAGE_CONTACT "vdbmarch developers <vdbmarch@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)

if(VDBMARCH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VDBMARCH_FUZZ)
  add_subdirectory(tests/fuzz/targets)
endif()

# Google Benchmark kernels (bench/kernels/README.md): on when the library is found, off
# (skipped) in the sanitizer and fuzz builds, whose timings mean nothing.
find_package(benchmark QUIET)
if(benchmark_FOUND AND NOT VDBMARCH_SANITIZE AND NOT VDBMARCH_FUZZ)
  set(_vdbmarch_bench_default ON)
else()
  set(_vdbmarch_bench_default OFF)
endif()
option(VDBMARCH_BENCH "Build the Google Benchmark kernels (bench/kernels)" ${_vdbmarch_bench_default})
if(VDBMARCH_BENCH)
  add_subdirectory(bench/kernels)
endif()
