#pragma once
/// @file DenseLattice.h
/// The array a dense copy is written into (field/openvdb/Densify, field/nanovdb/NanoDensify):
/// every lattice point of M, [a − 1, b + 1]³, x slowest, z fastest, 0 until a tree's voxel
/// or tile is stored there.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/field/dense/DenseField.h"

namespace vdbmarch {

class DenseLattice {
public:
    /// @brief All zeros over `g`'s lattice. The copy must have been checked against the
    /// budget (chooseTraversal); an impossible size throws.
    explicit DenseLattice(const MediumGeometry& g) : mGeometry(g), mLo(g.latticeLo()), mDim(g.latticeDims()) {
        const std::uint64_t points = g.densePointCount();
        if (points == kSaturated || points > std::numeric_limits<std::size_t>::max() / sizeof(float))
            throw std::length_error("dense copy: lattice too large");
        mValues.assign(std::size_t(points), 0.0f);
    }

    /// @brief Stores voxel (x, y, z) of M's active box; distinct voxels may be stored from
    /// several threads at once. 64-bit offsets: a coordinate minus the origin cannot overflow.
    void store(std::int64_t x, std::int64_t y, std::int64_t z, float v) {
        mValues[(std::size_t(x - mLo[0]) * std::size_t(mDim[1]) + std::size_t(y - mLo[1])) * std::size_t(mDim[2]) +
                std::size_t(z - mLo[2])] = v;
    }

    /// @brief The dense field of what was stored.
    std::unique_ptr<DenseField> field() && { return std::make_unique<DenseField>(mGeometry, std::move(mValues)); }

private:
    MediumGeometry mGeometry;
    std::array<std::int64_t, 3> mLo, mDim;
    std::vector<float> mValues;
};

}  // namespace vdbmarch
