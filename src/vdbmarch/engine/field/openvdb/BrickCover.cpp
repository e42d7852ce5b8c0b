#include "vdbmarch/engine/field/openvdb/BrickCover.h"

#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/BrickCoverage.h"
#include "vdbmarch/engine/majorant/openvdb/LeafBounds.h"

namespace vdbmarch {

namespace {

VoxelBox voxelBox(const openvdb::CoordBBox& box) {
    VoxelBox v;
    for (int a = 0; a < 3; ++a) {
        v.lo[a] = box.min()[a];
        v.hi[a] = box.max()[a];
    }
    return v;
}

/// Calls f(VoxelBox) for each active tile above the leaves with a non-zero value.
template <class F>
void forEachTileBox(const openvdb::FloatTree& tree, F&& f) {
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        if (*tiles == 0.0f) continue;
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        f(voxelBox(box));
    }
}

}  // namespace

std::uint64_t densityBrickBound(const openvdb::FloatTree& tree) {
    std::uint64_t n = saturatingMul(tree.leafCount(), kCoverSlotsPerLeaf);
    forEachTileBox(tree, [&](const VoxelBox& box) { n = saturatingAdd(n, coveredBrickCount(box)); });
    return n;
}

std::vector<BrickMap::Occupied> coveredBricks(const openvdb::FloatTree& tree) {
    using Occupied = BrickMap::Occupied;
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(tree);
    // Up to 2³ bricks per leaf, each in its own slot: no locking, the same list for any
    // thread count once merged.
    std::vector<Occupied> out;
    // The leaves' slots and the tiles' bricks at once, so that pushing the tiles' does not
    // reallocate (a peak of twice the list) — within reason: the bound saturates.
    if (const std::uint64_t bound = densityBrickBound(tree); bound <= (std::uint64_t(1) << 26)) out.reserve(bound);
    out.resize(leaves.leafCount() * kCoverSlotsPerLeaf);
    for (Occupied& b : out) b.origin = unusedBrickSlot();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.leafCount()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const openvdb::CoordBBox box = nonZeroBounds(leaves.leaf(i));
            if (box.empty()) continue;
            std::size_t slot = i * kCoverSlotsPerLeaf;
            coverBox(voxelBox(box), [&](const Occupied& b) { out[slot++] = b; });
        }
    });
    forEachTileBox(tree, [&](const VoxelBox& box) { coverBox(box, [&](const Occupied& b) { out.push_back(b); }); });
    return mergeCoveredBricks(std::move(out));
}

std::vector<BrickOrigin> densityBricks(const openvdb::FloatTree& tree) { return originsOf(coveredBricks(tree)); }

}  // namespace vdbmarch
