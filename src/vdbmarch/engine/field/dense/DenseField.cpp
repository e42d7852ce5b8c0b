#include "vdbmarch/engine/field/dense/DenseField.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/UniformBrick.h"

namespace vdbmarch {

DenseField::DenseField(const MediumGeometry& geometry, std::vector<float> values)
    : mGeometry(geometry), mValues(std::move(values)) {
    // The caller has checked the copy against the memory budget (denseCopyBytes), so the
    // lattice is far below 2³¹ points per axis; a geometry that bypassed that check, or
    // values of the wrong size, must not turn into out-of-bounds reads.
    const std::array<std::int64_t, 3> lo = geometry.latticeLo(), dim = geometry.latticeDims();
    std::uint64_t points = 1;
    for (int a = 0; a < 3; ++a) {
        if (lo[a] < std::numeric_limits<int>::min() || dim[a] < 1 || dim[a] > std::numeric_limits<int>::max())
            throw std::length_error("dense medium: lattice axis out of the int range");
        mLo[a] = int(lo[a]);
        mDim[a] = int(dim[a]);
        points = saturatingMul(points, std::uint64_t(dim[a]));
    }
    if (points != mValues.size()) throw std::length_error("dense medium: values do not match the lattice");
    const bool nearest = geometry.interpolation == Interpolation::Nearest;
    // Trilinear: cell c = [c, c + 1] between lattice points; nearest: voxel i's own cell
    // [i − ½, i + ½]. A cell is occupied when any value it interpolates is > 0.
    for (int a = 0; a < 3; ++a) {
        mCellOrigin[a] = nearest ? mLo[a] - 0.5 : mLo[a];
        mCellDims[a] = nearest ? mDim[a] : mDim[a] - 1;
    }
    mOccupied.assign(std::size_t(mCellDims[0]) * mCellDims[1] * mCellDims[2], 0);
    const int corner = nearest ? 0 : 1;
    for (int i = 0; i < mCellDims[0]; ++i)
        for (int j = 0; j < mCellDims[1]; ++j)
            for (int k = 0; k < mCellDims[2]; ++k) {
                bool any = false;
                for (int c = 0; c < 8 && !any; ++c) {
                    const int di = ((c >> 2) & 1) * corner, dj = ((c >> 1) & 1) * corner, dk = (c & 1) * corner;
                    any = mValues[(std::size_t(i + di) * mDim[1] + (j + dj)) * mDim[2] + (k + dk)] > 0.0f;
                }
                mOccupied[(std::size_t(i) * mCellDims[1] + j) * mCellDims[2] + k] = any;
            }
    buildBricks();
    if (!nearest) buildUniform();  // nearest walks voxel cells, never bricks of lattice cells
}

void DenseField::buildUniform() {
    for (int a = 0; a < 3; ++a) {
        mUniformLo[a] = brickFloor(mLo[a]);
        mUniformDims[a] = mCellDims[a] > 0 ? ((mLo[a] + mCellDims[a] - 1 - mUniformLo[a]) >> kBrickShift) + 1 : 0;
    }
    mUniform.assign(std::size_t(mUniformDims[0]) * mUniformDims[1] * mUniformDims[2], 0.0f);
    // A brick inside the copy is read as rows of the array; one at its edge through the
    // sampler, which reads 0 outside (the same values).
    auto uniformAt = [&](const BrickOrigin& o, float& value) {
        int l[3];
        for (int a = 0; a < 3; ++a) {
            l[a] = o[a] - mLo[a];
            if (l[a] < 0 || l[a] + kBrick >= mDim[a]) {
                Sampler s(*this);
                return latticeUniform(s, o, value);
            }
        }
        const float* first = &mValues[(std::size_t(l[0]) * mDim[1] + l[1]) * mDim[2] + l[2]];
        value = *first;
        for (int i = 0; i <= kBrick; ++i)
            for (int j = 0; j <= kBrick; ++j) {
                const float* row = first + (std::size_t(i) * mDim[1] + j) * mDim[2];
                for (int k = 0; k <= kBrick; ++k)
                    if (row[k] != value) return false;
            }
        return true;
    };
    tbb::parallel_for(0, mUniformDims[0], [&](int bi) {
        for (int bj = 0; bj < mUniformDims[1]; ++bj)
            for (int bk = 0; bk < mUniformDims[2]; ++bk) {
                const BrickOrigin o{{mUniformLo[0] + bi * kBrick, mUniformLo[1] + bj * kBrick, mUniformLo[2] + bk * kBrick}};
                float value;
                const bool uniform = uniformAt(o, value);
                mUniform[(std::size_t(bi) * mUniformDims[1] + bj) * mUniformDims[2] + bk] = uniformDensityOf(uniform, value);
            }
    });
}

void DenseField::buildBricks() {
    for (int a = 0; a < 3; ++a) mBrickDims[a] = (mCellDims[a] + kBrick - 1) / kBrick;
    mBricks.assign(std::size_t(mBrickDims[0]) * mBrickDims[1] * mBrickDims[2], kEmpty);
    for (int bi = 0; bi < mBrickDims[0]; ++bi)
        for (int bj = 0; bj < mBrickDims[1]; ++bj)
            for (int bk = 0; bk < mBrickDims[2]; ++bk) {
                // Cells past the grid's end are empty, so a clipped brick is never full.
                std::size_t count = 0, total = std::size_t(kBrick) * kBrick * kBrick;
                for (int i = bi * kBrick; i < std::min((bi + 1) * kBrick, mCellDims[0]); ++i)
                    for (int j = bj * kBrick; j < std::min((bj + 1) * kBrick, mCellDims[1]); ++j)
                        for (int k = bk * kBrick; k < std::min((bk + 1) * kBrick, mCellDims[2]); ++k)
                            count += occupied(i, j, k);
                mBricks[(std::size_t(bi) * mBrickDims[1] + bj) * mBrickDims[2] + bk] =
                    count == 0 ? kEmpty : (count == total ? kFull : kPartial);
            }
}

void DenseField::spans(const Ray& ray, double t0, double t1, SpanList& out, bool cellLevel) const {
    out.clear();
    walkNested(
        ray, t0, t1, mCellOrigin, 1.0, kBrick, mCellDims,
        [&](const std::array<int, 3>& b, double ta, double tb) {
            const auto state = mBricks[(std::size_t(b[0]) * mBrickDims[1] + b[1]) * mBrickDims[2] + b[2]];
            if (state == kFull || (state == kPartial && !cellLevel)) appendSpan(out, ta, tb);
            return state == kPartial && cellLevel;
        },
        [&](const std::array<int, 3>& c, double sa, double sb) {
            if (occupied(c[0], c[1], c[2])) appendSpan(out, sa, sb);
        });
}

}  // namespace vdbmarch
