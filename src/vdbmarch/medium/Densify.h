#pragma once
/// @file Densify.h
/// Building the dense medium from the sparse one, and the rule that picks between them.
#include <cstdint>
#include <memory>
#include <string>

#include "vdbmarch/scene/Scene.h"

namespace vdbmarch {

class SparseMedium;
class DenseMedium;
struct MediumGeometry;

/// @brief The traversal decision of issue #2 / model.md §6 and the figures behind it.
struct TraversalChoice {
    bool dense = false;
    double occupancy = 0;          ///< active voxels / dense points
    std::uint64_t denseBytes = 0;  ///< ∏(bᵢ − aᵢ + 3) × 4
    std::uint64_t budgetBytes = 0; ///< min(2 GiB, 10 % of physical RAM)
    std::string reason;            ///< one line for -v
};

/// @brief auto: dense when the copy fits the budget and occupancy ≥ 25 %; a forced `dda`
/// over the budget is an Input error giving the size it would need.
TraversalChoice chooseTraversal(const MediumGeometry& geometry, Traversal requested);

/// @brief Copies the sanitised tree into a flat array over M's lattice points.
std::unique_ptr<DenseMedium> densify(const SparseMedium& sparse);

}  // namespace vdbmarch
