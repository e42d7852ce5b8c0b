#pragma once
/// @file BrickCoverage.h
/// The tree-independent half of a field's bricks (core/Brick.h): a lattice cell
/// [c, c + 1]³ is non-zero only if a corner voxel is, so the non-zero voxels' box [lo, hi]
/// of a leaf or an active tile reaches the cells [lo − 1, hi], cut here into the bricks
/// they touch and merged into one entry per brick. Each tree (field/openvdb/BrickCover.h,
/// field/nanovdb/NanoBricks.h) finds its leaves' and tiles' boxes and hands them here.
#include <array>
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/majorant/BrickMap.h"

namespace vdbmarch {

/// An inclusive box of voxels; empty when lo > hi on an axis.
struct VoxelBox {
    std::array<std::int32_t, 3> lo{{0, 0, 0}}, hi{{-1, -1, -1}};
    bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
};

/// Bricks up to which rays walk a BrickMap instead of a tree (past it, SparseField walks
/// OpenVDB's tree; NanoField is not built).
constexpr std::uint64_t kMaxMapBricks = std::uint64_t(1) << 24;

/// A leaf is one brick, and its cells [lo − 1, hi] reach at most the brick below it on
/// each axis: 2³ slots a leaf.
constexpr std::size_t kCoverSlotsPerLeaf = 8;

/// @brief How many bricks the cells [lo − 1, hi] of `voxels` touch (saturating).
std::uint64_t coveredBrickCount(const VoxelBox& voxels);

/// @brief Calls emit(BrickMap::Occupied) for each brick the cells [lo − 1, hi] of `voxels`
/// touch, with the box of those cells inside it.
template <class Emit>
void coverBox(const VoxelBox& voxels, Emit&& emit) {
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
        from[a] = brickFloor(voxels.lo[a] - 1);
        to[a] = brickFloor(voxels.hi[a]);
    }
    // 64-bit counters: a box ending near INT_MAX must not overflow `+= kBrickSize`.
    for (std::int64_t x = from[0]; x <= to[0]; x += kBrickSize)
        for (std::int64_t y = from[1]; y <= to[1]; y += kBrickSize)
            for (std::int64_t z = from[2]; z <= to[2]; z += kBrickSize) {
                BrickMap::Occupied b;
                b.origin = {{int(x), int(y), int(z)}};
                for (int a = 0; a < 3; ++a) {
                    const std::int64_t o = b.origin[a];
                    b.lo[a] = std::int8_t(std::max<std::int64_t>(std::int64_t(voxels.lo[a]) - 1, o) - o);
                    b.hi[a] = std::int8_t(std::min<std::int64_t>(voxels.hi[a], o + kBrickSize - 1) - o);
                }
                emit(b);
            }
}

/// @brief An origin no brick has (not a multiple of kBrickSize): an unused slot.
inline BrickOrigin unusedBrickSlot() { return BrickOrigin{{1, 1, 1}}; }

/// @brief `covered` without its unused slots, sorted by origin, one entry per brick
/// holding the union of its boxes: the same list whatever order the slots were filled in.
std::vector<BrickMap::Occupied> mergeCoveredBricks(std::vector<BrickMap::Occupied> covered);

/// @brief The origins of `covered`, in its order.
std::vector<BrickOrigin> originsOf(const std::vector<BrickMap::Occupied>& covered);

}  // namespace vdbmarch
