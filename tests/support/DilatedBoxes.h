#pragma once
/// @file DilatedBoxes.h
/// The traversal truth of model.md §6 for HDDA tests: every leaf's box of non-zero active
/// voxels and every active tile's box, each dilated by one voxel, and M itself.
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch::test {

struct Box {
    Vec3 lo, hi;
};

/// @brief The dilated boxes of every leaf's non-zero active voxels and of all active tiles.
inline std::vector<Box> dilatedBoxes(const openvdb::FloatTree& tree) {
    std::vector<Box> out;
    auto add = [&](const openvdb::Coord& o, int dim) {
        const Vec3 lo(o.x() - 1.0, o.y() - 1.0, o.z() - 1.0);
        out.push_back({lo, lo + Vec3(dim + 1.0)});
    };
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        openvdb::CoordBBox bb;  // by brute force over the voxels, unlike the HDDA's tables
        for (auto v = leaf->cbeginValueOn(); v; ++v)
            if (*v != 0.0f) bb.expand(v.getCoord());
        if (bb.empty()) continue;
        out.push_back({Vec3(bb.min().x() - 1.0, bb.min().y() - 1.0, bb.min().z() - 1.0),
                       Vec3(bb.max().x() + 1.0, bb.max().y() + 1.0, bb.max().z() + 1.0)});
    }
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
