find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE VDBMARCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(vdbmarch_tests ${VDBMARCH_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestVolumes.cpp)
target_include_directories(vdbmarch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(vdbmarch_tests PRIVATE ${VDBMARCH_WARNINGS})
target_compile_definitions(vdbmarch_tests PRIVATE
  VDBMARCH_SHARED_VDB_DIR="${PROJECT_SOURCE_DIR}/../shared/data/vdb"
  VDBMARCH_BINARY="$<TARGET_FILE:vdbmarch>"
  VDBMARCH_MAKE_SAMPLE="$<TARGET_FILE:vdbmarch_make_sample>"
  VDBMARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VDBMARCH_BUILD_DIR="${CMAKE_BINARY_DIR}"
  VDBMARCH_DEFAULT_OCIO_CONFIG="${CMAKE_BINARY_DIR}/share/vdbmarch/ocio/config.ocio")
target_link_libraries(vdbmarch_tests PRIVATE vdbmarch_lib OpenVDB::openvdb TBB::tbb
  PkgConfig::OIIO PkgConfig::OCIO GTest::gtest GTest::gtest_main)
add_dependencies(vdbmarch_tests vdbmarch vdbmarch_make_sample)
gtest_discover_tests(vdbmarch_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OCIO=")
