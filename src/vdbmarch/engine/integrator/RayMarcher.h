#pragma once
/// @file RayMarcher.h
/// The single-scattering estimator of model.md §5–6 over any medium that provides
/// `sampler()` (density in index space) and `spans()` (where density may be > 0).
/// It never knows whether the medium is sparse or dense.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "vdbmarch/engine/transmittance/CellDepth.h"
#include "vdbmarch/engine/transmittance/ExactOpticalDepth.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"
#include "vdbmarch/engine/integrator/MarchParams.h"
#include "vdbmarch/engine/medium/Phase.h"
#include "vdbmarch/engine/integrator/SampleHash.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

struct Radiance {
    Rgb L{0.0};  ///< in-scattered radiance (no background)
    Rgb T{1.0};  ///< transmittance T(0, ∞)
};

struct MarchCounters {
    std::uint64_t samples = 0;        ///< camera-ray samples evaluated
    std::uint64_t shadowSamples = 0;  ///< shadow-ray samples evaluated
};

/// @brief Identifies a camera sample for hashing: (pixel index, sample index).
struct SampleKey {
    std::uint64_t pixel = 0;
    std::uint32_t sample = 0;
};

template <class MediumT>
class RayMarcher {
public:
    RayMarcher(const MediumT& medium, const MarchParams& params)
        : mMedium(medium), mParams(params), mSampler(medium.sampler()), mPhaseE(params.lights.size()) {
        // The `exact` estimator's per-frame constants; each shadow ray adds its clip.
        mExact.pad = kPad * params.geometry.voxelSize;
        mExact.scale = params.densityScale;
        if (params.sigmaTMin > 0) mExact.stop = params.shadowTauStop / params.sigmaTMin;
        mExact.nearest = params.geometry.interpolation == Interpolation::Nearest;
    }

    /// @brief Radiance and transmittance along the world ray eye + t·dir, |dir| = 1.
    Radiance radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key);

    /// @brief The optical depth per unit σt, τ_l = ∫ d, from index point x toward `light`
    /// with the scene's estimator (model.md §6); `u` is the `lattice` offset (unused by
    /// `exact`). Stops once exp(−σt,min·τ) < min_transmittance.
    double shadowDepth(const Vec3& x, const MarchLight& light, double u);

    const MarchCounters& counters() const { return mCounters; }

private:
    Rgb transmittanceOf(double opticalDepthPerSigma) const;
    double latticeDepth(const Ray& ray, double s1, double u);

    // Span ends are widened by a hair: a sample that rounding puts just outside a span
    // has density 0 or within rounding of it, and both traversals must take it alike.
    static constexpr double kPad = 1e-9;

    const MediumT& mMedium;
    const MarchParams& mParams;
    typename MediumT::Sampler mSampler;
    SpanList mSpans, mShadowSpans;
    std::vector<Rgb> mPhaseE;  // p(cosθ_l)·E_l of the current camera ray
    ExactDepthQuery mExact;
    SparseLightCache::Cursor mCacheCursor;
    MarchCounters mCounters;
};

template <class MediumT>
Radiance RayMarcher<MediumT>::radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key) {
    Radiance out;
    const MarchParams& p = mParams;
    const MediumGeometry& g = p.geometry;
    const Ray ray{g.worldToIndex.apply(eye), g.worldToIndex.applyLinear(dir)};
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    if (!clipToBox(ray, g.boxLo, g.boxHi, t0, t1)) return out;
    mMedium.spans(ray, t0, t1, mSpans);
    if (mSpans.empty()) return out;

    // The phase function depends only on the ray and the light: once per ray.
    const std::size_t nLights = p.lights.size();
    for (std::size_t l = 0; l < nLights; ++l)
        mPhaseE[l] = p.lights[l].irradiance * henyeyGreenstein(p.g, dot(p.lights[l].dirWorld, dir));

    const double u = hashUniform(p.seed, key.pixel, key.sample, 0);
    const double h = p.h, pad = kPad * h;
    double L[3] = {0, 0, 0}, T[3] = {1, 1, 1};
    std::int64_t k = 0;
    bool opaque = false;  // early termination (model.md §6)
    for (const Span& s : mSpans) {
        if (opaque) break;
        const double first = std::ceil((s.t0 - pad - t0) / h - u);
        if (first > double(k)) k = static_cast<std::int64_t>(first);
        for (;; ++k) {
            const double t = t0 + (double(k) + u) * h;
            if (t >= t1 || t > s.t1 + pad) break;
            const Vec3 x = ray.at(t);
            const double d = mSampler.density(x) * p.densityScale;
            ++mCounters.samples;
            if (!(d > 0)) continue;
            Rgb inscatter(0.0);
            for (std::size_t l = 0; l < nLights; ++l) {
                // Negative: no cache, or none here (a brick it left to exact shadow rays).
                double depth = -1.0;
                if (p.lightCache)
                    depth = p.lightCache->depth(l, x, mCacheCursor, [&](const Vec3& y, std::size_t li, Vec3& exit) {
                        return cellDepth(mSampler, y, p.lights[li].dirIndex, p.densityScale, exit);
                    });
                if (depth < 0) {
                    const double ul = p.shadowEstimator == ShadowEstimator::Lattice
                                          ? hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(l)))
                                          : 0.0;
                    depth = shadowDepth(x, p.lights[l], ul);
                }
                inscatter += mPhaseE[l] * transmittanceOf(depth);
            }
            if (p.greySigmaT) {
                const double tau = p.sigmaT[0] * d * h, absorbed = -std::expm1(-tau), kept = std::exp(-tau);
                for (int c = 0; c < 3; ++c) {
                    L[c] += T[c] * p.albedo[c] * absorbed * inscatter[c];
                    T[c] *= kept;
                }
            } else {
                for (int c = 0; c < 3; ++c) {
                    const double tau = p.sigmaT[c] * d * h;
                    L[c] += T[c] * p.albedo[c] * -std::expm1(-tau) * inscatter[c];
                    T[c] *= std::exp(-tau);
                }
            }
            if (std::max(T[0], std::max(T[1], T[2])) < p.minT) {
                opaque = true;
                break;
            }
        }
    }
    out.L = Rgb(L[0], L[1], L[2]);
    out.T = Rgb(T[0], T[1], T[2]);
    return out;
}

template <class MediumT>
double RayMarcher<MediumT>::shadowDepth(const Vec3& x, const MarchLight& light, double u) {
    const MarchParams& p = mParams;
    const MediumGeometry& g = p.geometry;
    const Ray ray{x, light.dirIndex};
    double s0 = 0, s1 = std::numeric_limits<double>::infinity();
    if (!clipToBox(ray, g.boxLo, g.boxHi, s0, s1)) return 0.0;
    // Coarse spans (whole bricks) are a superset of the fine ones and cost far less to
    // find: an extra sample or cell there reads only zeros, which neither estimator adds,
    // so the depth is the same bits.
    mMedium.coarseSpans(ray, s0, s1, mShadowSpans);
    if (p.shadowEstimator == ShadowEstimator::Lattice) return latticeDepth(ray, s1, u);
    mExact.s0 = s0;
    mExact.s1 = s1;
    return exactOpticalDepth(mSampler, ray, mShadowSpans, mExact, mCounters.shadowSamples);
}

template <class MediumT>
double RayMarcher<MediumT>::latticeDepth(const Ray& ray, double s1, double u) {
    const MarchParams& p = mParams;
    const double hs = p.hs, pad = kPad * hs;
    // Σ d·h_s instead of a product of exponentials: the same T_l up to rounding, one exp()
    // per shadow ray; every channel of T_l is below min_T exactly when
    // σt,min · Σ d·h_s > −ln(min_T).
    const double tauStop = p.shadowTauStop, sigmaMin = p.sigmaTMin;
    double depth = 0;
    std::int64_t m = 0;
    for (const Span& s : mShadowSpans) {
        const double first = std::ceil((s.t0 - pad) / hs - u);
        if (first > double(m)) m = static_cast<std::int64_t>(first);
        for (;; ++m) {
            const double t = (double(m) + u) * hs;
            if (t >= s1 || t > s.t1 + pad) break;
            const double d = mSampler.density(ray.at(t)) * p.densityScale;
            ++mCounters.shadowSamples;
            if (!(d > 0)) continue;
            depth += d * hs;
            if (sigmaMin * depth > tauStop) return depth;
        }
    }
    return depth;
}

template <class MediumT>
Rgb RayMarcher<MediumT>::transmittanceOf(double depth) const {
    const Rgb& s = mParams.sigmaT;
    if (mParams.greySigmaT) return Rgb(std::exp(-s.x * depth));
    return Rgb(std::exp(-s.x * depth), std::exp(-s.y * depth), std::exp(-s.z * depth));
}

}  // namespace vdbmarch
