#pragma once
// OpenVDB's grid types, with their Grid and Tree classes instantiated once (GridInstance.cpp.in)
// instead of in every file that names them.
//
// Without these declarations each translation unit that creates or casts a grid
// instantiates the whole class again, every virtual member with it (I/O, copy, merge,
// topology): that was 90 % of the compile time of the files that write grids
// (VdbLayout_test under ASan: 398 s -> 32 s), code the linker then threw away. Inline
// members are still inlined where they are called, so the hot paths (accessors,
// samplers, node iteration) compile as before.
//
// Include this instead of <openvdb/openvdb.h>, before other OpenVDB headers, and link
// vdbmarch_openvdb_grids (vdbmarch_lib does).

#include <openvdb/openvdb.h>

#define VDBMARCH_FOR_EACH_GRID(X) \
    X(openvdb::FloatGrid)         \
    X(openvdb::DoubleGrid)        \
    X(openvdb::Int32Grid)         \
    X(openvdb::Int64Grid)         \
    X(openvdb::BoolGrid)          \
    X(openvdb::MaskGrid)          \
    X(openvdb::Vec3SGrid)         \
    X(openvdb::Vec3DGrid)

#define VDBMARCH_EXTERN_GRID(GridT)                       \
    extern template class openvdb::Grid<GridT::TreeType>; \
    extern template class openvdb::tree::Tree<GridT::TreeType::RootNodeType>;

VDBMARCH_FOR_EACH_GRID(VDBMARCH_EXTERN_GRID)

#undef VDBMARCH_EXTERN_GRID
