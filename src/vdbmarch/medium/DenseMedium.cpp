#include "vdbmarch/medium/DenseMedium.h"

namespace vdbmarch {

DenseMedium::DenseMedium(const MediumGeometry& geometry, std::vector<float> values)
    : mGeometry(geometry), mValues(std::move(values)) {
    for (int a = 0; a < 3; ++a) {
        mLo[a] = geometry.activeLo[a] - 1;
        mDim[a] = geometry.activeHi[a] - geometry.activeLo[a] + 3;
    }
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
}

void DenseMedium::spans(const Ray& ray, double t0, double t1, SpanList& out) const {
    out.clear();
    walk(ray, t0, t1, [&](const std::array<int, 3>& c, double ta, double tb) {
        if (!occupied(c[0], c[1], c[2])) return true;
        if (!out.empty() && out.back().t1 >= ta) {
            out.back().t1 = tb;
        } else {
            out.push_back({ta, tb});
        }
        return true;
    });
}

}  // namespace vdbmarch
