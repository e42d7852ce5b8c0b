#pragma once
/// @file LightCacheBuild.h
/// Builds the light cache (SparseLightCache.h) over a field from the transmittance code
/// itself: every stored τ_l is an exact shadow ray of ShadowTracer, and the near field
/// is its single-cell chord, through the same field and traversal the frame renders with.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "vdbmarch/engine/field/openvdb/BrickCover.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/transmittance/ShadowTracer.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"

namespace vdbmarch {

/// @brief Fills `cache` over `bricks` for every light of `params`, in the calling task
/// arena; `progress` as SparseLightCache::build calls it.
template <class FieldT>
void buildLightCache(const FieldT& field, const MarchParams& params, std::vector<BrickOrigin> bricks,
                     const SparseLightCache::Settings& settings, const SparseLightCache::Progress& progress,
                     SparseLightCache& cache) {
    using Tracer = ShadowTracer<FieldT, ShadowEstimator::Exact>;
    // A cell is steep where the density's range over its corners could bend τ_l inside it
    // by more than the tolerance: 1D interpolation error ≤ f''·L²/8 with f'' = ∂_l d ≤
    // √3·range / h and a chord L ≤ √3·h (h the longest voxel edge), times σt,max.
    double h = 0;
    for (int c = 0; c < 3; ++c)
        h = std::max(h, length(Vec3(params.geometry.indexToWorld.m[0][c], params.geometry.indexToWorld.m[1][c],
                                    params.geometry.indexToWorld.m[2][c])));
    const double steepRange =
        settings.tolerance / (3.0 * std::sqrt(3.0) / 8.0 * settings.sigmaTMax * params.medium.densityScale * h);
    auto steepCells = [&](const BrickOrigin& b, std::vector<BrickOrigin>& cells) {
        auto sampler = field.sampler();
        float v[8];
        for (int i = 0; i < kBrickSize; ++i)
            for (int j = 0; j < kBrickSize; ++j)
                for (int k = 0; k < kBrickSize; ++k) {
                    sampler.corners(b[0] + i, b[1] + j, b[2] + k, v);
                    const auto [lo, hi] = std::minmax_element(v, v + 8);
                    if (double(*hi) - double(*lo) > steepRange) cells.push_back({{b[0] + i, b[1] + j, b[2] + k}});
                }
    };
    auto exactRays = [&] {
        auto tracer = std::make_shared<Tracer>(field, params);
        return [tracer, &params](const Vec3& p, std::size_t l) { return tracer->depth(p, params.lights.directional[l], 0.0); };
    };
    // With nearest interpolation the field has no trilinear cells to integrate.
    SparseLightCache::NearFieldFactory nearField;
    if (params.geometry.interpolation != Interpolation::Nearest)
        nearField = [&] {
            auto tracer = std::make_shared<Tracer>(field, params);
            return [tracer, &params](const Vec3& x, std::size_t l, Vec3& exit) {
                return tracer->nearField(x, params.lights.directional[l], exit);
            };
        };
    cache.build(std::move(bricks), params.lights.directional.size(), settings, exactRays, steepCells, progress, nearField);
}

}  // namespace vdbmarch
