# vdbmarch_bench_kernels: Google Benchmark kernels of the engine's trilinear-sample rate
# per core (issue 6 item 3); see README.md here. Added by the top-level VDBMARCH_BENCH option.
if(NOT benchmark_FOUND)
  message(FATAL_ERROR "VDBMARCH_BENCH=ON needs Google Benchmark (Debian: libbenchmark-dev)")
endif()

file(GLOB VDBMARCH_BENCH_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vdbmarch_bench_kernels ${VDBMARCH_BENCH_KERNEL_SOURCES})
target_compile_options(vdbmarch_bench_kernels PRIVATE ${VDBMARCH_WARNINGS})
target_include_directories(vdbmarch_bench_kernels SYSTEM PRIVATE ${_ovdb_inc})
target_link_libraries(vdbmarch_bench_kernels PRIVATE vdbmarch_lib OpenVDB::openvdb TBB::tbb benchmark::benchmark)
# Where the sample cloud is looked for, and the generator run when it is absent.
target_compile_definitions(vdbmarch_bench_kernels PRIVATE
  VDBMARCH_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VDBMARCH_BENCH_MAKE_SAMPLE="$<TARGET_FILE:vdbmarch_make_sample>")
add_dependencies(vdbmarch_bench_kernels vdbmarch_make_sample)
