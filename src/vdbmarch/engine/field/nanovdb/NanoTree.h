#pragma once
/// @file NanoTree.h
/// What the NanoVDB field reads of a float grid's tree, node by node: its leaves and the
/// boxes of its active tiles. Includes NanoVDB: keep it out of widely included headers.
#include <cstdint>

#include <nanovdb/NanoVDB.h>

#include "vdbmarch/engine/field/BrickCoverage.h"

namespace vdbmarch {

using NanoFloatGrid = nanovdb::NanoGrid<float>;
using NanoFloatTree = nanovdb::NanoTree<float>;
using NanoLeaf = NanoFloatTree::LeafNodeType;

/// @brief The box of a node's tile at `ijk` (its origin), `dim` voxels on a side.
inline VoxelBox tileBox(const nanovdb::Coord& ijk, std::int64_t dim) {
    VoxelBox b;
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = ijk[a];
        b.hi[a] = std::int32_t(std::min<std::int64_t>(std::int64_t(ijk[a]) + dim - 1, INT32_MAX));
    }
    return b;
}

/// @brief Calls f(box, value) for each active tile above the leaves (lower, upper and root
/// nodes' tiles), in the tree's order.
template <class F>
void forEachActiveTile(const NanoFloatTree& tree, F&& f) {
    const auto& root = tree.root();
    for (std::uint32_t i = 0; i < root.tileCount(); ++i) {
        const auto* tile = root.data()->tile(i);
        if (!tile->isChild() && tile->state) f(tileBox(tile->origin(), NanoFloatTree::RootType::ChildNodeType::DIM), tile->value);
    }
    auto nodes = [&](auto level, const auto* first, std::uint32_t count) {
        using NodeT = std::remove_cv_t<std::remove_pointer_t<decltype(first)>>;
        (void)level;
        for (std::uint32_t n = 0; n < count; ++n) {
            const NodeT& node = first[n];
            for (std::uint32_t t = 0; t < NodeT::SIZE; ++t)
                if (!node.childMask().isOn(t) && node.valueMask().isOn(t))
                    f(tileBox(node.offsetToGlobalCoord(t), NodeT::ChildNodeType::DIM), node.data()->getValue(t));
        }
    };
    nodes(2, tree.template getFirstNode<2>(), tree.nodeCount(2));
    nodes(1, tree.template getFirstNode<1>(), tree.nodeCount(1));
}

/// @brief The box of `leaf`'s active voxels with a non-zero value; empty if none.
inline VoxelBox nonZeroBounds(const NanoLeaf& leaf) {
    VoxelBox box;
    bool any = false;
    const nanovdb::Coord o = leaf.origin();
    for (std::uint32_t n = 0; n < NanoLeaf::SIZE; ++n) {
        if (!leaf.valueMask().isOn(n) || leaf.data()->mValues[n] == 0.0f) continue;
        const std::int32_t c[3] = {o[0] + std::int32_t(n >> 6), o[1] + std::int32_t((n >> 3) & 7), o[2] + std::int32_t(n & 7)};
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = any ? std::min(box.lo[a], c[a]) : c[a];
            box.hi[a] = any ? std::max(box.hi[a], c[a]) : c[a];
        }
        any = true;
    }
    return box;
}

}  // namespace vdbmarch
