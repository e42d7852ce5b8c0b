#pragma once
/// @file BrickCover.h
/// The 8³-cell bricks (origins on multiples of 8) whose lattice cells can hold density,
/// from an OpenVDB tree's leaves and active tiles (field/BrickCoverage.h has the rule).
/// Includes OpenVDB: include it only where the sparse tree is at hand.
#include <array>
#include <cstdint>
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/majorant/BrickMap.h"

namespace vdbmarch {

/// @brief Upper bound of densityBricks(tree).size(), without building the list.
std::uint64_t densityBrickBound(const openvdb::FloatTree& tree);

/// @brief The bricks, sorted and unique, found in parallel in the calling task arena.
std::vector<BrickOrigin> densityBricks(const openvdb::FloatTree& tree);

/// @brief The same bricks, each with the box of its cells that can hold density (the
/// union over the leaves and tiles that reach it of their cells [lo − 1, hi]).
std::vector<BrickMap::Occupied> coveredBricks(const openvdb::FloatTree& tree);

}  // namespace vdbmarch
