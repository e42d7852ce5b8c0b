#pragma once
/// @file LightCache.h
/// An option beyond model.md (`--light-cache`): the shadow optical depth Σ d·h_s toward
/// each directional light, marched once from every lattice point of M with the exact
/// shadow-ray rules, then interpolated trilinearly at each camera sample. It trades a
/// shadow ray per sample for one per lattice point; docs/model.md gives its measured error.
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/medium/MediumGeometry.h"
#include "vdbmarch/medium/Trilinear.h"

namespace vdbmarch {

class LightCache {
public:
    /// @brief Bytes a cache for `lights` lights needs over `geometry`'s lattice.
    static std::uint64_t bytesFor(const MediumGeometry& geometry, std::size_t lights) {
        return geometry.densePointCount() * lights * sizeof(float);
    }

    /// @brief Fills the cache in parallel. Each task calls makeTask() once for its own
    /// marcher `f(point, light, pointIndex) -> depth`, which must depend only on its
    /// arguments, so the cache is the same for any thread count.
    template <class TaskFactory>
    void build(const MediumGeometry& geometry, std::size_t lights, TaskFactory&& makeTask);

    /// @brief Interpolated Σ d·h_s toward light `l` at index-space point x (inside M).
    double depth(std::size_t l, const Vec3& x) const {
        const double bx = std::floor(x.x), by = std::floor(x.y), bz = std::floor(x.z);
        const int i = clampAxis(int(bx) - mLo[0], 0), j = clampAxis(int(by) - mLo[1], 1),
                  k = clampAxis(int(bz) - mLo[2], 2);
        const float* d = &mDepth[l * mPerLight + (std::size_t(i) * mDim[1] + j) * mDim[2] + k];
        const std::size_t sy = mDim[2], sx = std::size_t(mDim[1]) * mDim[2];
        const float v[8] = {d[0], d[1], d[sy], d[sy + 1], d[sx], d[sx + 1], d[sx + sy], d[sx + sy + 1]};
        return trilinear(v, x.x - bx, x.y - by, x.z - bz);
    }

private:
    // The base corner stays one short of the last point so all eight corners exist.
    int clampAxis(int v, int a) const { return v < 0 ? 0 : (v > mDim[a] - 2 ? mDim[a] - 2 : v); }

    int mLo[3] = {0, 0, 0}, mDim[3] = {0, 0, 0};
    std::size_t mPerLight = 0;
    std::vector<float> mDepth;
};

}  // namespace vdbmarch

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

template <class TaskFactory>
void vdbmarch::LightCache::build(const MediumGeometry& geometry, std::size_t lights, TaskFactory&& makeTask) {
    for (int a = 0; a < 3; ++a) {
        mLo[a] = geometry.activeLo[a] - 1;
        mDim[a] = geometry.activeHi[a] - geometry.activeLo[a] + 3;
    }
    mPerLight = std::size_t(mDim[0]) * mDim[1] * mDim[2];
    mDepth.assign(mPerLight * lights, 0.0f);
    for (std::size_t l = 0; l < lights; ++l)
        tbb::parallel_for(tbb::blocked_range<int>(0, mDim[0]), [&](const tbb::blocked_range<int>& r) {
            auto march = makeTask();
            for (int i = r.begin(); i != r.end(); ++i)
                for (int j = 0; j < mDim[1]; ++j)
                    for (int k = 0; k < mDim[2]; ++k) {
                        const std::size_t n = (std::size_t(i) * mDim[1] + j) * mDim[2] + k;
                        const Vec3 p(mLo[0] + i, mLo[1] + j, mLo[2] + k);
                        mDepth[l * mPerLight + n] = static_cast<float>(march(p, l, n));
                    }
        });
}
