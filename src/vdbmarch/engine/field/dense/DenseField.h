#pragma once
/// @file DenseField.h
/// The medium copied into a flat array over the lattice points of M (∏(bᵢ − aᵢ + 3)
/// points), with a per-cell occupancy mask walked by the dense Amanatides–Woo DDA and a
/// uniform density per index-space brick (UniformBrick.h).
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/majorant/CellWalk.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

class DenseField {
public:
    /// @brief Takes `values` over lattice points [a − 1, b + 1]³, x slowest, z fastest.
    DenseField(const MediumGeometry& geometry, std::vector<float> values);

    const MediumGeometry& geometry() const { return mGeometry; }

    /// @brief Value at lattice point (i, j, k) (absolute index coordinates), 0 outside.
    float value(int i, int j, int k) const {
        i -= mLo[0]; j -= mLo[1]; k -= mLo[2];
        if (unsigned(i) >= unsigned(mDim[0]) || unsigned(j) >= unsigned(mDim[1]) || unsigned(k) >= unsigned(mDim[2]))
            return 0.0f;
        return mValues[(std::size_t(i) * mDim[1] + j) * mDim[2] + k];
    }

    class Sampler {
    public:
        explicit Sampler(const DenseField& m) : mM(m) {}
        double density(const Vec3& p) const {
            return densityAt(*this, p, mM.mGeometry.interpolation == Interpolation::Nearest);
        }

        /// @brief The value of voxel (i, j, k), 0 outside.
        float voxel(int i, int j, int k) const { return mM.value(i, j, k); }

        /// @brief The uniform density of the brick holding cell (i, j, k) (UniformBrick.h).
        float uniformDensity(int i, int j, int k) const { return mM.uniformDensity(i, j, k); }
        /// Whether uniformDensity() answers from the table (not with nearest interpolation).
        bool uniformTable() const { return !mM.mUniform.empty(); }

        /// @brief The eight lattice values of cell [i, i+1]×[j, j+1]×[k, k+1] (absolute
        /// index coordinates), in the corner order of trilinear().
        [[gnu::always_inline]] void corners(int ci, int cj, int ck, float v[8]) const {
            const int i = ci - mM.mLo[0], j = cj - mM.mLo[1], k = ck - mM.mLo[2];
            if (i >= 0 && j >= 0 && k >= 0 && i + 1 < mM.mDim[0] && j + 1 < mM.mDim[1] && k + 1 < mM.mDim[2]) {
                const std::size_t sy = mM.mDim[2], sx = std::size_t(mM.mDim[1]) * mM.mDim[2];
                const float* d = &mM.mValues[i * sx + j * sy + k];
                v[0] = d[0];      v[1] = d[1];
                v[2] = d[sy];     v[3] = d[sy + 1];
                v[4] = d[sx];     v[5] = d[sx + 1];
                v[6] = d[sx + sy]; v[7] = d[sx + sy + 1];
            } else {
                for (int c = 0; c < 8; ++c) v[c] = mM.value(ci + ((c >> 2) & 1), cj + ((c >> 1) & 1), ck + (c & 1));
            }
        }

    private:
        const DenseField& mM;
    };

    Sampler sampler() const { return Sampler(*this); }

    /// @brief Spans within [t0, t1] made of consecutive occupied cells (dense DDA). The
    /// walk runs over 8³-cell bricks first: empty bricks are skipped, full bricks are
    /// reported whole, and only partly occupied bricks are walked cell by cell.
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const { spans(ray, t0, t1, out, true); }

    /// @brief The non-empty bricks only, partly occupied ones reported whole: a coarser
    /// superset for estimators that walk the cells themselves (the `exact` shadow rays).
    void coarseSpans(const Ray& ray, double t0, double t1, SpanList& out) const { spans(ray, t0, t1, out, false); }

    /// @brief The DDA itself: calls visit(cell, ta, tb) for every cell of the cell grid
    /// crossed in [t0, t1] ∩ grid, in order. Cells are the unit cells between lattice
    /// points (trilinear) or the voxels' own cells (nearest); see cellOrigin().
    template <class Visit>
    void walk(const Ray& ray, double t0, double t1, Visit&& visit) const;

    /// @brief The uniform density of the brick holding cell (i, j, k): 0 outside the copy.
    float uniformDensity(int i, int j, int k) const {
        const int c[3] = {i, j, k};
        std::size_t n = 0;
        for (int a = 0; a < 3; ++a) {
            const unsigned b = unsigned(brickFloor(c[a]) - mUniformLo[a]) >> kBrickShift;
            if (b >= unsigned(mUniformDims[a])) return 0.0f;
            n = n * std::size_t(mUniformDims[a]) + b;
        }
        return mUniform[n];
    }

    Vec3 cellOrigin() const { return mCellOrigin; }
    const std::array<int, 3>& cellDims() const { return mCellDims; }
    bool occupied(int i, int j, int k) const {
        return mOccupied[(std::size_t(i) * mCellDims[1] + j) * mCellDims[2] + k] != 0;
    }

private:
    MediumGeometry mGeometry;
    std::vector<float> mValues;
    std::array<int, 3> mLo{}, mDim{};
    Vec3 mCellOrigin;
    std::array<int, 3> mCellDims{};
    std::vector<std::uint8_t> mOccupied;

    static constexpr int kBrick = kBrickSize;
    enum BrickState : std::uint8_t { kEmpty = 0, kPartial = 1, kFull = 2 };
    std::array<int, 3> mBrickDims{};
    std::vector<std::uint8_t> mBricks;
    void buildBricks();
    // Index-space bricks (origins multiples of kBrickSize, unlike mBricks' grid from the
    // copy's corner) over the lattice cells, brick mUniformLo first.
    std::array<int, 3> mUniformLo{}, mUniformDims{};
    std::vector<float> mUniform;
    void buildUniform();
    void spans(const Ray& ray, double t0, double t1, SpanList& out, bool cellLevel) const;
};

}  // namespace vdbmarch

template <class Visit>
void vdbmarch::DenseField::walk(const Ray& ray, double t0, double t1, Visit&& visit) const {
    Vec3 hi = mCellOrigin + Vec3(mCellDims[0], mCellDims[1], mCellDims[2]);
    if (!clipToBox(ray, mCellOrigin, hi, t0, t1)) return;
    walkCells(ray, t0, t1, mCellOrigin, 1.0, mCellDims, visit);
}
