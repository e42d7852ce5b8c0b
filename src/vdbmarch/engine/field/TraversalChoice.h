#pragma once
/// @file TraversalChoice.h
/// The rule that picks between the sparse traversal and a dense copy (issue #2, model.md
/// §6), from a field's geometry alone, and what a dense copy costs.
#include <cstdint>
#include <string>

#include "vdbmarch/engine/Options.h"

namespace vdbmarch {

struct MediumGeometry;

/// @brief The traversal decision of issue #2 / model.md §6 and the figures behind it.
struct TraversalChoice {
    bool dense = false;
    double occupancy = 0;              ///< active voxels / dense points
    std::uint64_t denseBytes = 0;      ///< denseCopyBytes(): values, occupancy, bricks (saturating)
    std::uint64_t budgetBytes = 0;     ///< memoryBudgetBytes(), what a dense copy is refused over
    std::uint64_t autoLimitBytes = 0;  ///< min(2 GiB, 10 % of physical RAM): auto's size limit
    std::string reason;                ///< one line for -v
};

/// @brief Bytes a dense copy of M needs: 4 per lattice point, 1 per cell (occupancy) and 1
/// per 8³-cell brick, saturating at UINT64_MAX (never wraps, so never "fits" by accident).
std::uint64_t denseCopyBytes(const MediumGeometry& geometry);

/// Occupancy from which `auto` takes the dense DDA: measured by bench/occupancy.py (the
/// HDDA over the brick pool wins up to ≈ 4 %, loses 8–19 % from 7.9 % up; issue #25).
inline constexpr double kDenseOccupancy = 0.05;

/// @brief auto: dense when the copy fits min(2 GiB, 10 % of RAM), fits the memory budget
/// next to `otherBytes` (the light cache, allocated beside it) and occupancy ≥
/// kDenseOccupancy. A
/// forced `dda` whose copy does not fit the budget next to `otherBytes` is refused with a
/// usage error (exit 2) naming both sizes.
TraversalChoice chooseTraversal(const MediumGeometry& geometry, Traversal requested, std::uint64_t otherBytes = 0);

}  // namespace vdbmarch
