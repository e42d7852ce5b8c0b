#pragma once
/// @file LeafBounds.h
/// Where a leaf holds density: the bounding box of its non-zero active voxels. Both the
/// HDDA's spans and the light cache's bricks are built from it.
#include "vdbmarch/core/openvdb/Grids.h"

namespace vdbmarch {

/// @brief The index box of `leaf`'s active voxels with a non-zero value; empty if none.
inline openvdb::CoordBBox nonZeroBounds(const openvdb::FloatTree::LeafNodeType& leaf) {
    openvdb::CoordBBox box;  // empty
    for (auto it = leaf.cbeginValueOn(); it; ++it)
        if (*it != 0.0f) box.expand(it.getCoord());
    return box;
}

}  // namespace vdbmarch
