#pragma once
/// @file LightCache.h
/// An option beyond model.md (`--light-cache`): the shadow optical depth Σ d·h_s toward
/// each directional light, marched once from every lattice point of M with the exact
/// shadow-ray rules, then interpolated trilinearly at each camera sample. It trades a
/// shadow ray per sample for one per lattice point; docs/model.md gives its measured error.
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/medium/MediumGeometry.h"
#include "vdbmarch/medium/Trilinear.h"

namespace vdbmarch {

class LightCache {
public:
    /// @brief Bytes a cache for `lights` lights needs over `geometry`'s lattice, saturating
    /// at UINT64_MAX (never wraps, so an impossible cache never "fits" a budget).
    static std::uint64_t bytesFor(const MediumGeometry& geometry, std::size_t lights) {
        return saturatingMul(saturatingMul(geometry.densePointCount(), lights), sizeof(float));
    }

    /// @brief Fills the cache in parallel over rows of lattice points (one light, one x,
    /// one y; all z), in the calling thread's task arena. Each task calls makeTask() once
    /// for its own marcher `f(point, light, pointIndex) -> depth`, which must depend only
    /// on its arguments, so the cache is the same for any thread count. The caller has
    /// checked bytesFor() against the memory budget; an impossible size throws.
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
    const std::array<std::int64_t, 3> lo = geometry.latticeLo(), dim = geometry.latticeDims();
    for (int a = 0; a < 3; ++a) {
        if (lo[a] < std::numeric_limits<int>::min() || dim[a] < 2 || dim[a] > std::numeric_limits<int>::max())
            throw std::length_error("light cache: lattice axis out of the int range");
        mLo[a] = int(lo[a]);
        mDim[a] = int(dim[a]);
    }
    const std::uint64_t points = geometry.densePointCount();
    if (bytesFor(geometry, lights) > std::numeric_limits<std::size_t>::max() / 2)
        throw std::length_error("light cache: lattice too large");
    mPerLight = std::size_t(points);
    mDepth.assign(mPerLight * lights, 0.0f);
    // One row per (light, x, y): every light in one parallel loop (no join and idle tail
    // per light, as with a loop of x slabs per light), and thousands of rows to balance
    // shadow rays of very different lengths. Values depend only on (point, light), not on
    // which task computes them.
    const std::size_t rowsPerLight = std::size_t(mDim[0]) * std::size_t(mDim[1]);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rowsPerLight * lights), [&](const tbb::blocked_range<std::size_t>& r) {
        auto march = makeTask();
        for (std::size_t row = r.begin(); row != r.end(); ++row) {
            const std::size_t l = row / rowsPerLight, xy = row % rowsPerLight;
            const int i = int(xy / std::size_t(mDim[1])), j = int(xy % std::size_t(mDim[1]));
            const std::size_t base = xy * std::size_t(mDim[2]);
            float* out = &mDepth[l * mPerLight + base];
            for (int k = 0; k < mDim[2]; ++k) {
                const Vec3 p(double(mLo[0]) + i, double(mLo[1]) + j, double(mLo[2]) + k);
                out[k] = static_cast<float>(march(p, l, base + std::size_t(k)));
            }
        }
    });
}
