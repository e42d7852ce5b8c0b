#pragma once
/// @file Brick.h
/// The one 8³ brick every stage shares: OpenVDB's leaf node (8³ voxels), the brick map's
/// bit, the dense field's occupancy block and the light cache's unit are all this brick,
/// on origins that are multiples of 8 in index space. Its size and the brick a voxel or
/// a cell falls in are defined here once.
#include <array>

namespace vdbmarch {

inline constexpr int kBrickSize = 8;  ///< voxels (or lattice cells) per brick edge
inline constexpr int kBrickShift = 3;  ///< log2(kBrickSize): brick coordinate = index >> kBrickShift
static_assert(1 << kBrickShift == kBrickSize);

/// A brick's origin, each coordinate a multiple of kBrickSize.
using BrickOrigin = std::array<int, 3>;

/// @brief The origin coordinate of the brick holding index coordinate i (floor, also for
/// negative i: two's complement).
constexpr int brickFloor(int i) { return i & ~(kBrickSize - 1); }

/// @brief The brick holding voxel or cell (i, j, k).
constexpr BrickOrigin brickOf(int i, int j, int k) { return {{brickFloor(i), brickFloor(j), brickFloor(k)}}; }

/// @brief Whether two origins name the same brick, coordinate by coordinate. (std::array's
/// == compiles to one 8-byte and one 4-byte load of three ints just stored one by one: a
/// store-forwarding stall on every lookup, 16 % of the exact walk's time where measured.)
constexpr bool sameBrick(const BrickOrigin& a, const BrickOrigin& b) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

}  // namespace vdbmarch
