find_package(GTest REQUIRED)
include(GoogleTest)

# Three executables, so that each test process loads only what it needs (most of a small
# test's time was dynamic linking of OpenImageIO's 260 libraries):
#   vdbmarch_tests        in-process tests of the library (no OCIO, no OIIO);
#   vdbmarch_image_tests  in-process tests that check images with OIIO or OCIO;
#   vdbmarch_cli_tests    tests that run the vdbmarch binary (tests/cli, tests/pipeline/cluster and
#                         any test calling runCli / runGuarded / runHostile). The sanitizer
#                         build leaves these out (VDBMARCH_CLI_TESTS): its binary's code is
#                         the library the in-process tests run under the sanitizers.
file(GLOB_RECURSE _all_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(_unit_tests "")
set(_image_tests "")
set(_cli_tests "")
set(_guard_tests "")
foreach(_t IN LISTS _all_tests)
  file(READ ${_t} _text)
  if(_t MATCHES "/tests/cli/guard/")
    # The binary's guards against hostile input and farm limits: run in both builds.
    list(APPEND _guard_tests ${_t})
  elseif(_t MATCHES "/tests/(cli|pipeline/cluster)/" OR _text MATCHES "runCli|runGuarded|runHostile")
    list(APPEND _cli_tests ${_t})
  elseif(_text MATCHES "#include <OpenImageIO/|#include <OpenColorIO/")
    list(APPEND _image_tests ${_t})
  else()
    list(APPEND _unit_tests ${_t})
  endif()
endforeach()

if(VDBMARCH_SANITIZE)
  set(_cli_default OFF)
else()
  set(_cli_default ON)
endif()
option(VDBMARCH_CLI_TESTS "Build the tests that run the vdbmarch binary" ${_cli_default})

set(VDBMARCH_TEST_DEFINITIONS
  VDBMARCH_SHARED_VDB_DIR="${PROJECT_SOURCE_DIR}/../shared/data/vdb"
  VDBMARCH_BINARY="$<TARGET_FILE:vdbmarch>"
  VDBMARCH_MAKE_SAMPLE="$<TARGET_FILE:vdbmarch_make_sample>"
  VDBMARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VDBMARCH_BUILD_DIR="${CMAKE_BINARY_DIR}"
  VDBMARCH_DEFAULT_OCIO_CONFIG="${CMAKE_BINARY_DIR}/share/vdbmarch/ocio/config.ocio"
  VDBMARCH_BINARY_SANITIZED=$<BOOL:${VDBMARCH_SANITIZE}>)

# A hang fails in minutes: every test has a timeout (seconds; the Slurm cluster test and
# the corpus take the longest).
set(VDBMARCH_TEST_TIMEOUT 300 CACHE STRING "ctest TIMEOUT of each test, in seconds")

# The tests' own code is checks, not the hot path (the library keeps its build type's
# flags): -O1 compiles them in 60 % of -O3's time (VdbLayout_test: 71 s -> 45 s).
set(VDBMARCH_TEST_OPT_FLAGS -O1 CACHE STRING "optimisation flags of the test sources")
if(VDBMARCH_SANITIZE)
  # The sanitizer build checks the product's code with ASan and UBSan (every file of src/
  # and tools/, the kernels included, which the in-process tests run); the tests' own
  # code with ASan alone: UBSan's checks were 40 % of its compile (RealPyroQuadrature_test
  # 24.4 -> 14.9 s) and the tests' arithmetic is not what they are there to check.
  list(APPEND VDBMARCH_TEST_OPT_FLAGS -fno-sanitize=undefined)
endif()
# The tests of files and scenes (tests/pipeline) spend their time in the library and in
# I/O, not in their own code: -O0 compiles them in about half the time (VolumeLoader_test
# 17.5 -> 10 s in the release build, 31 -> 15 s under the sanitizers) and leaves their run
# time as it was. The engine's tests keep -O1: they instantiate the marcher's and the
# traversals' templates, whose run time -O0 would multiply (FeatureConsistency under ASan
# 15 -> 84 s); so do the binary's (tests/cli), which -O0 compiles no faster (Cli_test 12.6
# s with the precompiled header at -O1, 14.3 s at -O0 without it).
set(VDBMARCH_IO_TEST_OPT_FLAGS -O0 CACHE STRING "optimisation flags of tests/pipeline")
# The tests that run the binary (vdbmarch_cli_tests, vdbmarch_guard_tests) are drivers: a
# process started, its files read back. Their own code is compiled at -O0 with a
# precompiled header of their own at -O0 (RealFiles_test 14.6 s at -O1 -> 10.4 s), and in
# the sanitizer build without the sanitizers: the binary they run is the instrumented code
# (EmptyValues_test 47 s of a 4-job build -> 8 s alone).
set(VDBMARCH_CLI_TEST_OPT_FLAGS -O0 CACHE STRING "optimisation flags of the tests that run the binary")
if(VDBMARCH_SANITIZE)
  list(APPEND VDBMARCH_CLI_TEST_OPT_FLAGS -fno-sanitize=all)
endif()

# Most test sources include OpenVDB and GoogleTest, the bulk of their compile time: they
# are parsed once, as a precompiled header that the test support builds and the three
# executables reuse (VDBMARCH_TEST_PCH=OFF to compare).
option(VDBMARCH_TEST_PCH "Precompile OpenVDB's and GoogleTest's headers for the tests" ON)
set(_test_pch "${PROJECT_SOURCE_DIR}/src/vdbmarch/core/openvdb/Grids.h" <gtest/gtest.h> <string> <vector> <functional>)

# The guard tests host the drivers' precompiled header; vdbmarch_cli_tests reuses it.
set(_driver_targets vdbmarch_guard_tests vdbmarch_cli_tests)

function(vdbmarch_test_target name)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(name IN_LIST _driver_targets)
    target_compile_options(${name} PRIVATE ${VDBMARCH_WARNINGS} ${VDBMARCH_CLI_TEST_OPT_FLAGS})
  else()
    target_compile_options(${name} PRIVATE ${VDBMARCH_WARNINGS} ${VDBMARCH_TEST_OPT_FLAGS})
  endif()
  target_compile_definitions(${name} PRIVATE ${VDBMARCH_TEST_DEFINITIONS})
  if(NOT VDBMARCH_TEST_PCH)
  elseif(name STREQUAL vdbmarch_test_support OR name STREQUAL vdbmarch_guard_tests)
    target_precompile_headers(${name} PRIVATE ${_test_pch})
  elseif(name STREQUAL vdbmarch_cli_tests)
    target_precompile_headers(${name} REUSE_FROM vdbmarch_guard_tests)
  else()
    target_precompile_headers(${name} REUSE_FROM vdbmarch_test_support)
  endif()
endfunction()

# The test volumes and helpers, compiled once for the three executables.
add_library(vdbmarch_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/TestVolumes.cpp)
vdbmarch_test_target(vdbmarch_test_support)
target_link_libraries(vdbmarch_test_support PUBLIC vdbmarch_lib OpenVDB::openvdb TBB::tbb GTest::gtest)

function(vdbmarch_test_executable name)
  add_executable(${name} ${ARGN})
  foreach(_src IN LISTS ARGN)
    if(_src MATCHES "/tests/pipeline/" AND NOT name IN_LIST _driver_targets)
      # Its own flags, after the target's (the last -O wins); the precompiled header is
      # built with the target's and GCC refuses it at another optimisation level.
      set_source_files_properties(${_src} PROPERTIES
        COMPILE_OPTIONS "${VDBMARCH_IO_TEST_OPT_FLAGS}" SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
  vdbmarch_test_target(${name})
  target_link_libraries(${name} PRIVATE vdbmarch_test_support vdbmarch_lib OpenVDB::openvdb TBB::tbb GTest::gtest
                        GTest::gtest_main)
  add_dependencies(${name} vdbmarch_make_sample vdbmarch_preview)
  if(VDBMARCH_CLI_TESTS)
    add_dependencies(${name} vdbmarch)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OCIO=" TIMEOUT ${VDBMARCH_TEST_TIMEOUT})
endfunction()

vdbmarch_test_executable(vdbmarch_tests ${_unit_tests})
vdbmarch_test_executable(vdbmarch_image_tests ${_image_tests})
target_link_libraries(vdbmarch_image_tests PRIVATE PkgConfig::OIIO PkgConfig::OCIO)
# The guard tests run the binary of their own build, under ASan+UBSan in the sanitizer build.
vdbmarch_test_executable(vdbmarch_guard_tests ${_guard_tests})
add_dependencies(vdbmarch_guard_tests vdbmarch vdbmarch_volume)
target_link_libraries(vdbmarch_guard_tests PRIVATE PkgConfig::OIIO PkgConfig::OCIO)
if(VDBMARCH_CLI_TESTS)
  vdbmarch_test_executable(vdbmarch_cli_tests ${_cli_tests})
  target_link_libraries(vdbmarch_cli_tests PRIVATE PkgConfig::OIIO PkgConfig::OCIO)
endif()
