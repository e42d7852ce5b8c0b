#include "vdbmarch/medium/BrickCover.h"

#include <algorithm>

#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/traverse/LeafBounds.h"

namespace vdbmarch {

namespace {

/// Brick origins per axis covering the cells [lo − 1, hi] of voxel box [lo, hi].
void brickRange(const openvdb::CoordBBox& voxels, int from[3], int to[3]) {
    for (int a = 0; a < 3; ++a) {
        from[a] = (voxels.min()[a] - 1) & ~7;
        to[a] = voxels.max()[a] & ~7;
    }
}

template <class F>
void forEachTileBox(const openvdb::FloatTree& tree, F&& f) {
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        if (*tiles == 0.0f) continue;
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        f(box);
    }
}

std::uint64_t rangeCount(const int from[3], const int to[3]) {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) n = saturatingMul(n, std::uint64_t((std::int64_t(to[a]) - from[a]) / 8 + 1));
    return n;
}

}  // namespace

std::uint64_t densityBrickBound(const openvdb::FloatTree& tree) {
    std::uint64_t n = saturatingMul(tree.leafCount(), 8);
    forEachTileBox(tree, [&](const openvdb::CoordBBox& box) {
        int from[3], to[3];
        brickRange(box, from, to);
        n = saturatingAdd(n, rangeCount(from, to));
    });
    return n;
}

std::vector<BrickOrigin> densityBricks(const openvdb::FloatTree& tree) {
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(tree);
    // Up to 2³ bricks per leaf, each in its own slot: no locking, the same list for any
    // thread count once sorted.
    const BrickOrigin none{{1, 1, 1}};  // not a multiple of 8
    std::vector<BrickOrigin> out(leaves.leafCount() * 8, none);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.leafCount()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const openvdb::CoordBBox box = nonZeroBounds(leaves.leaf(i));
            if (box.empty()) continue;
            int from[3], to[3];
            brickRange(box, from, to);
            std::size_t slot = i * 8;
            for (int x = from[0]; x <= to[0]; x += 8)
                for (int y = from[1]; y <= to[1]; y += 8)
                    for (int z = from[2]; z <= to[2]; z += 8) out[slot++] = {{x, y, z}};
        }
    });
    out.erase(std::remove(out.begin(), out.end(), none), out.end());
    forEachTileBox(tree, [&](const openvdb::CoordBBox& box) {
        int from[3], to[3];
        brickRange(box, from, to);
        for (std::int64_t x = from[0]; x <= to[0]; x += 8)
            for (std::int64_t y = from[1]; y <= to[1]; y += 8)
                for (std::int64_t z = from[2]; z <= to[2]; z += 8) out.push_back({{int(x), int(y), int(z)}});
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace vdbmarch
