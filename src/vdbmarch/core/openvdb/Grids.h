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
// Include this instead of <openvdb/openvdb.h> wherever a grid type is named, and link
// vdbmarch_openvdb_grids (vdbmarch_lib does). Other OpenVDB headers may come first: they
// only declare templates, and nothing may instantiate a grid before these lines. CMake
// reads the VDBMARCH_LINKED_GRID lines below to generate one instantiation per type.

#include <openvdb/openvdb.h>

#define VDBMARCH_LINKED_GRID(GridT)                       \
    extern template class openvdb::Grid<GridT::TreeType>; \
    extern template class openvdb::tree::Tree<GridT::TreeType::RootNodeType>

VDBMARCH_LINKED_GRID(openvdb::FloatGrid);
VDBMARCH_LINKED_GRID(openvdb::DoubleGrid);
VDBMARCH_LINKED_GRID(openvdb::Int32Grid);
VDBMARCH_LINKED_GRID(openvdb::Int64Grid);
VDBMARCH_LINKED_GRID(openvdb::BoolGrid);
VDBMARCH_LINKED_GRID(openvdb::MaskGrid);
VDBMARCH_LINKED_GRID(openvdb::Vec3SGrid);
VDBMARCH_LINKED_GRID(openvdb::Vec3DGrid);

#undef VDBMARCH_LINKED_GRID
