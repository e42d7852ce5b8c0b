#include "vdbmarch/engine/field/openvdb/BrickCover.h"

#include <algorithm>

#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/majorant/openvdb/LeafBounds.h"

namespace vdbmarch {

namespace {

/// Brick origins per axis covering the cells [lo − 1, hi] of voxel box [lo, hi].
void brickRange(const openvdb::CoordBBox& voxels, int from[3], int to[3]) {
    for (int a = 0; a < 3; ++a) {
        from[a] = brickFloor(voxels.min()[a] - 1);
        to[a] = brickFloor(voxels.max()[a]);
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

// A leaf is one brick, and its cells [lo − 1, hi] reach at most the brick below it on
// each axis: 2³ slots a leaf.
constexpr std::size_t kSlotsPerLeaf = 8;

std::uint64_t rangeCount(const int from[3], const int to[3]) {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) n = saturatingMul(n, std::uint64_t((std::int64_t(to[a]) - from[a]) / kBrickSize + 1));
    return n;
}

}  // namespace

std::uint64_t densityBrickBound(const openvdb::FloatTree& tree) {
    std::uint64_t n = saturatingMul(tree.leafCount(), kSlotsPerLeaf);
    forEachTileBox(tree, [&](const openvdb::CoordBBox& box) {
        int from[3], to[3];
        brickRange(box, from, to);
        n = saturatingAdd(n, rangeCount(from, to));
    });
    return n;
}

std::vector<BrickMap::Occupied> coveredBricks(const openvdb::FloatTree& tree) {
    using Occupied = BrickMap::Occupied;
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(tree);
    // Up to 2³ bricks per leaf, each in its own slot: no locking, the same list for any
    // thread count once sorted.
    const BrickOrigin none{{1, 1, 1}};  // not a multiple of kBrickSize
    // Cells [lo − 1, hi] of the voxel box, cut to each brick they reach.
    auto cover = [](const openvdb::CoordBBox& voxels, auto&& emit) {
        int from[3], to[3];
        brickRange(voxels, from, to);
        for (std::int64_t x = from[0]; x <= to[0]; x += kBrickSize)
            for (std::int64_t y = from[1]; y <= to[1]; y += kBrickSize)
                for (std::int64_t z = from[2]; z <= to[2]; z += kBrickSize) {
                    Occupied b;
                    b.origin = {{int(x), int(y), int(z)}};
                    for (int a = 0; a < 3; ++a) {
                        const std::int64_t o = b.origin[a];
                        b.lo[a] = std::int8_t(std::max<std::int64_t>(std::int64_t(voxels.min()[a]) - 1, o) - o);
                        b.hi[a] = std::int8_t(std::min<std::int64_t>(voxels.max()[a], o + kBrickSize - 1) - o);
                    }
                    emit(b);
                }
    };
    std::vector<Occupied> out;
    // The leaves' slots and the tiles' bricks at once, so that pushing the tiles' does not
    // reallocate (a peak of twice the list) — within reason: the bound saturates.
    if (const std::uint64_t bound = densityBrickBound(tree); bound <= (std::uint64_t(1) << 26)) out.reserve(bound);
    out.resize(leaves.leafCount() * kSlotsPerLeaf);
    for (Occupied& b : out) b.origin = none;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.leafCount()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const openvdb::CoordBBox box = nonZeroBounds(leaves.leaf(i));
            if (box.empty()) continue;
            std::size_t slot = i * kSlotsPerLeaf;
            cover(box, [&](const Occupied& b) { out[slot++] = b; });
        }
    });
    out.erase(std::remove_if(out.begin(), out.end(), [&](const Occupied& b) { return b.origin == none; }), out.end());
    forEachTileBox(tree, [&](const openvdb::CoordBBox& box) { cover(box, [&](const Occupied& b) { out.push_back(b); }); });
    // Sorted by origin, then one entry per brick holding the union of its boxes.
    std::sort(out.begin(), out.end(), [](const Occupied& a, const Occupied& b) { return a.origin < b.origin; });
    std::size_t w = 0;
    for (std::size_t r = 0; r < out.size(); ++r) {
        if (w > 0 && out[w - 1].origin == out[r].origin) {
            for (int a = 0; a < 3; ++a) {
                out[w - 1].lo[a] = std::min(out[w - 1].lo[a], out[r].lo[a]);
                out[w - 1].hi[a] = std::max(out[w - 1].hi[a], out[r].hi[a]);
            }
        } else {
            out[w++] = out[r];
        }
    }
    out.resize(w);
    return out;
}

std::vector<BrickOrigin> densityBricks(const openvdb::FloatTree& tree) {
    const std::vector<BrickMap::Occupied> covered = coveredBricks(tree);
    std::vector<BrickOrigin> out(covered.size());
    for (std::size_t i = 0; i < covered.size(); ++i) out[i] = covered[i].origin;
    return out;
}

}  // namespace vdbmarch
