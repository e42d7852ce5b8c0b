#pragma once
/// @file ShadowTracer.h
/// Shadow rays (model.md §2, §6): the optical depth per unit σt, τ_l = ∫ d, from an index
/// point toward a light through the medium's box, by the estimator fixed for the frame —
/// `exact` (cell by cell, ExactOpticalDepth.h) or `lattice` (fixed steps h_s, StepLoop.h).
/// Camera rays and the light cache's build both trace through this; the estimator is a
/// template argument, so no sample branches on it.
#include <algorithm>
#include <cstdint>
#include <limits>

#include "vdbmarch/engine/Options.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/light/DirectionalLight.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"
#include "vdbmarch/engine/majorant/StepLoop.h"
#include "vdbmarch/engine/transmittance/CellDepth.h"
#include "vdbmarch/engine/transmittance/ExactOpticalDepth.h"

namespace vdbmarch {

/// One per thread: it owns a sampler (an accessor) and a span buffer.
template <class FieldT, ShadowEstimator Estimator>
class ShadowTracer {
public:
    ShadowTracer(const FieldT& field, const MarchParams& params)
        : mField(field), mParams(params), mSampler(field.sampler()) {
        // The `exact` estimator's per-frame constants; each shadow ray adds its clip.
        mExact.pad = kStepPad * params.geometry.voxelSize;
        mExact.scale = params.medium.densityScale;
        if (params.medium.sigmaTMin > 0) mExact.stop = params.shadowTauStop / params.medium.sigmaTMin;
        mExact.nearest = params.geometry.interpolation == Interpolation::Nearest;
    }

    /// @brief τ_l from index point x toward `light`; `u` is the `lattice` offset (unused
    /// by `exact`). Stops once exp(−σt,min·τ) < min_transmittance.
    double depth(const Vec3& x, const DirectionalLight& light, double u) {
        return depthAlong(Ray{x, light.dirIndex}, std::numeric_limits<double>::infinity(), u);
    }

    /// @brief τ from index point x along `dirIndex` (a unit world direction in index
    /// space) for at most `distance` world units: toward a point light.
    double depthToward(const Vec3& x, const Vec3& dirIndex, double distance, double u) {
        return depthAlong(Ray{x, dirIndex}, distance, u);
    }

    /// @brief The light cache's near field: τ_l across x's own lattice cell and where
    /// the ray leaves it (CellDepth.h).
    double nearField(const Vec3& x, const DirectionalLight& light, Vec3& exit) {
        return cellDepth(mSampler, x, light.dirIndex, mParams.medium.densityScale, exit);
    }

    /// Shadow samples (lattice) or cells (exact) read so far.
    std::uint64_t samples() const { return mSamples; }

private:
    double depthAlong(const Ray& ray, double sMax, double u) {
        const MediumGeometry& g = mParams.geometry;
        double s0 = 0, s1 = std::numeric_limits<double>::infinity();
        if (!clipToBox(ray, g.boxLo, g.boxHi, s0, s1)) return 0.0;
        if (sMax < s1) {  // a point light inside or before the box
            s1 = sMax;
            if (!(s1 > s0)) return 0.0;
        }
        // Coarse spans (whole bricks) are a superset of the fine ones and cost far less
        // to find: an extra sample or cell there reads only zeros, which neither
        // estimator adds, so the depth is the same bits.
        mField.coarseSpans(ray, s0, s1, mSpans);
        if constexpr (Estimator == ShadowEstimator::Lattice) {
            return latticeDepth(ray, s1, u);
        } else {
            mExact.s0 = s0;
            mExact.s1 = s1;
            return exactOpticalDepth(mSampler, ray, mSpans, mExact, mSamples);
        }
    }

    double latticeDepth(const Ray& ray, double s1, double u) {
        const MarchParams& p = mParams;
        // Σ d·h_s instead of a product of exponentials: the same T_l up to rounding, one
        // exp() per shadow ray; every channel of T_l is below min_T exactly when
        // σt,min · Σ d·h_s > −ln(min_T).
        double depth = 0;
        forEachStep(mSpans, 0.0, s1, p.hs, u, [&](double t, std::int64_t) {
            const double d = mSampler.density(ray.at(t)) * p.medium.densityScale;
            ++mSamples;
            if (!(d > 0)) return true;
            depth += d * p.hs;
            return !(p.medium.sigmaTMin * depth > p.shadowTauStop);
        });
        return depth;
    }

    const FieldT& mField;
    const MarchParams& mParams;
    typename FieldT::Sampler mSampler;
    SpanList mSpans;
    ExactDepthQuery mExact;
    std::uint64_t mSamples = 0;
};

}  // namespace vdbmarch
