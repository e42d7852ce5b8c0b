# libFuzzer targets (clang only): configure with -DVDBMARCH_FUZZ=ON, see scripts/fuzz.sh.
foreach(name layout scene nvdb)
  add_executable(vdbmarch_${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(vdbmarch_${name}_fuzz PRIVATE vdbmarch_lib OpenVDB::openvdb TBB::tbb)
  target_include_directories(vdbmarch_${name}_fuzz SYSTEM PRIVATE ${_ovdb_inc})
  target_link_options(vdbmarch_${name}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
