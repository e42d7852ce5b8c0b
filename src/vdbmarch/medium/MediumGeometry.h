#pragma once
/// @file MediumGeometry.h
/// Where the medium is: its index-to-world placement and its support box M (model.md §1).
#include <array>
#include <cstdint>

#include "vdbmarch/core/Affine.h"
#include "vdbmarch/scene/Scene.h"

namespace vdbmarch {

struct MediumGeometry {
    Affine indexToWorld;
    Affine worldToIndex;
    double voxelSize = 1;            ///< smallest |A·e_i| (OpenVDB voxelSize())
    std::array<int, 3> activeLo{};   ///< integer index box [a, b] of active voxels and tiles
    std::array<int, 3> activeHi{};
    Vec3 boxLo, boxHi;               ///< M in continuous index space
    std::uint64_t activeVoxels = 0;
    Interpolation interpolation = Interpolation::Trilinear;

    /// @brief Sets M from [a, b]: [a − 1, b + 1] (trilinear) or [a − ½, b + ½] (nearest).
    void setSupport(Interpolation interp);
    /// @brief World-space AABB of M's eight corners.
    void worldBounds(Vec3& lo, Vec3& hi) const;
    /// @brief Points of a dense copy of M: ∏(bᵢ − aᵢ + 3).
    std::uint64_t densePointCount() const;
};

}  // namespace vdbmarch
