#pragma once
/// @file DilatedBoxes.h
/// The traversal truth of model.md §6 for HDDA tests: every leaf with an active voxel and
/// every active tile, as its dilated index box [o − 1, o + dim], and M itself.
#include <vector>

#include <openvdb/openvdb.h>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch::test {

struct Box {
    Vec3 lo, hi;
};

/// @brief The dilated boxes of all leaves with an active voxel and all active tiles.
inline std::vector<Box> dilatedBoxes(const openvdb::FloatTree& tree) {
    std::vector<Box> out;
    auto add = [&](const openvdb::Coord& o, int dim) {
        const Vec3 lo(o.x() - 1.0, o.y() - 1.0, o.z() - 1.0);
        out.push_back({lo, lo + Vec3(dim + 1.0)});
    };
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)
        if (!leaf->isEmpty()) add(leaf->origin(), 8);
    for (auto it = tree.cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) continue;
        openvdb::CoordBBox bb;
        it.getBoundingBox(bb);
        add(bb.min(), bb.dim().x());
    }
    return out;
}

/// @brief M = [a − 1, b + 1] of the tree's active bounding box.
inline Box mediumBox(const openvdb::FloatTree& tree) {
    openvdb::CoordBBox bb;
    tree.evalActiveVoxelBoundingBox(bb);
    return {Vec3(bb.min().x() - 1.0, bb.min().y() - 1.0, bb.min().z() - 1.0),
            Vec3(bb.max().x() + 1.0, bb.max().y() + 1.0, bb.max().z() + 1.0)};
}

}  // namespace vdbmarch::test
