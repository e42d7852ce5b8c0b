#pragma once
/// @file MediumGeometry.h
/// Where the medium is: its index-to-world placement and its support box M (model.md §1).
#include <array>
#include <cstdint>
#include <string>

#include "vdbmarch/core/Affine.h"
#include "vdbmarch/engine/Options.h"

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

    /// Index coordinates the renderer reads reach two past [a, b] (the lattice [a − 1,
    /// b + 1] and a trilinear corner beyond it); keeping [a, b] this far inside the int32
    /// range leaves room for those reads and for rounding at |x| ≈ 2³¹.
    static constexpr int kIndexMargin = 16;

    /// @brief Sets M from [a, b]: [a − 1, b + 1] (trilinear) or [a − ½, b + ½] (nearest).
    void setSupport(Interpolation interp);
    /// @brief World-space AABB of M's eight corners.
    void worldBounds(Vec3& lo, Vec3& hi) const;

    /// @brief First lattice point of a dense copy of M, a − 1, per axis (64-bit: no overflow).
    std::array<std::int64_t, 3> latticeLo() const;
    /// @brief Lattice points of a dense copy per axis, bᵢ − aᵢ + 3 (up to 2³² + 2).
    std::array<std::int64_t, 3> latticeDims() const;
    /// @brief Points of a dense copy of M, ∏(bᵢ − aᵢ + 3), saturating at UINT64_MAX.
    std::uint64_t densePointCount() const;

    /// @brief Empty when [a, b] lies at least kIndexMargin inside the int32 range, else
    /// a phrase saying which axis does not (the render refuses such grids: exit 3).
    std::string indexRangeProblem() const;
};

}  // namespace vdbmarch
