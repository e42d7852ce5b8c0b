#pragma once
/// @file RayMarcher.h
/// The single-scattering estimator of model.md §5–6 over any field that provides
/// `sampler()` (density in index space) and `spans()` (where density may be > 0); it
/// never knows whether the field is sparse or dense. The frame's choices are template
/// arguments, resolved once per frame (frame/Renderer.cpp): the shadow estimator and
/// whether a light cache answers first, so no sample branches on them.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/integrator/SampleHash.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"
#include "vdbmarch/engine/majorant/StepLoop.h"
#include "vdbmarch/engine/medium/GridTerms.h"
#include "vdbmarch/engine/medium/Phase.h"
#include "vdbmarch/engine/transmittance/ShadowTracer.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"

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

/// A light cache approximates `exact` shadow rays only (frame/Renderer.cpp refuses the rest).
template <class FieldT, ShadowEstimator Estimator, bool Cached = false>
class RayMarcher {
    static_assert(!Cached || Estimator == ShadowEstimator::Exact, "the light cache approximates exact shadow rays");

public:
    RayMarcher(const FieldT& field, const MarchParams& params)
        : mField(field), mParams(params), mSampler(field.sampler()), mShadow(field, params),
          mPhaseE(params.lights.size()) {
        if (params.terms) mTerms.emplace(*params.terms);
    }

    /// @brief Radiance and transmittance along the world ray eye + t·dir, |dir| = 1.
    Radiance radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key);

    MarchCounters counters() const { return {mSamples, mShadow.samples()}; }

private:
    bool findSpans(const Vec3& eye, const Vec3& dir, Ray& ray, double& t0, double& t1);
    bool termStep(double t, const Vec3& x, double raw, double d, const SampleKey& key, std::int64_t k, double L[3],
                  double T[3]);
    Rgb inscatter(const Vec3& x, const SampleKey& key, std::int64_t k);
    Rgb pointLight(const Vec3& x, const Light& light, const SampleKey& key, std::int64_t k, int l);
    Rgb transmittanceOf(double opticalDepthPerSigma) const;

    const FieldT& mField;
    const MarchParams& mParams;
    typename FieldT::Sampler mSampler;
    ShadowTracer<FieldT, Estimator> mShadow;
    SpanList mSpans;
    SpanList mEmissionSpans;
    std::optional<GridTermSampler> mTerms;  // set when the frame has grid terms
    std::vector<Rgb> mPhaseE;  // p(cosθ_l)·E_l of the current camera ray (directional lights)
    Vec3 mDir;                 // the current camera ray's world direction
    SparseLightCache::Cursor mCacheCursor;
    std::uint64_t mSamples = 0;
};

template <class FieldT, ShadowEstimator Estimator, bool Cached>
Radiance RayMarcher<FieldT, Estimator, Cached>::radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key) {
    Radiance out;
    const MarchParams& p = mParams;
    Ray ray;
    double t0, t1;
    if (!findSpans(eye, dir, ray, t0, t1)) return out;

    // The phase function depends only on the ray and a directional light: once per ray
    // (a point light's, per sample: inscatter).
    mDir = dir;
    for (std::size_t l = 0; l < p.lights.size(); ++l)
        if (!p.lights[l].point) mPhaseE[l] = p.lights[l].irradiance * henyeyGreenstein(p.g, dot(p.lights[l].dirWorld, dir));

    const double u = hashUniform(p.seed, key.pixel, key.sample, 0);
    const double h = p.h;
    double L[3] = {0, 0, 0}, T[3] = {1, 1, 1};
    forEachStep(mSpans, t0, t1, h, u, [&](double t, std::int64_t k) {
        const Vec3 x = ray.at(t);
        const double raw = mSampler.density(x);
        const double d = raw * p.densityScale;
        ++mSamples;
        if (mTerms) return termStep(t, x, raw, d, key, k, L, T);
        if (!(d > 0)) return true;
        const Rgb in = inscatter(x, key, k);
        if (p.greySigmaT) {
            const double tau = p.sigmaT[0] * d * h, absorbed = -std::expm1(-tau), kept = std::exp(-tau);
            for (int c = 0; c < 3; ++c) {
                L[c] += T[c] * p.albedo[c] * absorbed * in[c];
                T[c] *= kept;
            }
        } else {
            for (int c = 0; c < 3; ++c) {
                const double tau = p.sigmaT[c] * d * h;
                L[c] += T[c] * p.albedo[c] * -std::expm1(-tau) * in[c];
                T[c] *= std::exp(-tau);
            }
        }
        // Early termination (model.md §6).
        return !(std::max(T[0], std::max(T[1], T[2])) < p.minT);
    });
    out.L = Rgb(L[0], L[1], L[2]);
    out.T = Rgb(T[0], T[1], T[2]);
    return out;
}

/// The camera ray's index-space ray, its range [t0, t1] and its spans (mSpans): the
/// density's, and with model.md §8's emission the hull and union with the emission's.
/// False when there is nothing to march.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
bool RayMarcher<FieldT, Estimator, Cached>::findSpans(const Vec3& eye, const Vec3& dir, Ray& ray, double& t0, double& t1) {
    const MarchParams& p = mParams;
    const MediumGeometry& g = p.geometry;
    ray = Ray{g.worldToIndex.apply(eye), g.worldToIndex.applyLinear(dir)};
    t0 = 0;
    t1 = std::numeric_limits<double>::infinity();
    const bool inDensity = clipToBox(ray, g.boxLo, g.boxHi, t0, t1);
    if (inDensity) mField.spans(ray, t0, t1, mSpans);
    else mSpans.clear();
    if (mTerms) {
        // model.md §8: the medium is the union of the density's and the emission's
        // supports; [t0, t1] is the hull of both clips and the spans their union.
        mTerms->begin(eye, dir);
        double e0, e1;
        if (p.terms->emits() && !p.terms->emissionIsDensity && mTerms->emissionSpans(e0, e1, mEmissionSpans)) {
            t0 = inDensity ? std::min(t0, e0) : e0;
            t1 = inDensity ? std::max(t1, e1) : e1;
            mSpans.insert(mSpans.end(), mEmissionSpans.begin(), mEmissionSpans.end());
            sortAndMerge(mSpans);
        }
    }
    return !mSpans.empty();
}

/// One step with model.md §8's terms: the colour grid tints σs (σt unchanged, so shadows
/// are too) and the source adds T · j · w, w = −expm1(−τ) / (σt d), or h where σt d = 0
/// (exact for a constant medium and source over the step), before T *= exp(−τ).
template <class FieldT, ShadowEstimator Estimator, bool Cached>
bool RayMarcher<FieldT, Estimator, Cached>::termStep(double t, const Vec3& x, double raw, double d, const SampleKey& key,
                                                     std::int64_t k, double L[3], double T[3]) {
    const MarchParams& p = mParams;
    const Rgb j = p.terms->emits() ? mTerms->source(t, raw) : Rgb(0.0);
    if (!(d > 0)) {
        for (int c = 0; c < 3; ++c) L[c] += T[c] * j[c] * p.h;
        return true;
    }
    const Rgb in = inscatter(x, key, k);
    const Rgb albedo = p.terms->color ? p.albedo * mTerms->color(t) : p.albedo;
    if (p.greySigmaT) {
        const double st = p.sigmaT[0] * d, tau = st * p.h, absorbed = -std::expm1(-tau), kept = std::exp(-tau);
        const double w = st > 0 ? absorbed / st : p.h;
        for (int c = 0; c < 3; ++c) {
            L[c] += T[c] * (albedo[c] * absorbed * in[c] + j[c] * w);
            T[c] *= kept;
        }
    } else {
        for (int c = 0; c < 3; ++c) {
            const double st = p.sigmaT[c] * d, tau = st * p.h, absorbed = -std::expm1(-tau);
            L[c] += T[c] * (albedo[c] * absorbed * in[c] + j[c] * (st > 0 ? absorbed / st : p.h));
            T[c] *= std::exp(-tau);
        }
    }
    return !(std::max(T[0], std::max(T[1], T[2])) < p.minT);
}

/// Σ_l p(cos θ_l)·E_l·T_l(x): light arriving at the k-th sample x of the camera ray.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
Rgb RayMarcher<FieldT, Estimator, Cached>::inscatter(const Vec3& x, const SampleKey& key, std::int64_t k) {
    const MarchParams& p = mParams;
    Rgb sum(0.0);
    for (std::size_t l = 0; l < p.lights.size(); ++l) {
        if (p.lights[l].point) {
            sum += pointLight(x, p.lights[l], key, k, int(l));
            continue;
        }
        // Negative: no cache, or none here (a brick it left to exact shadow rays).
        double depth = -1.0;
        if constexpr (Cached)
            depth = p.lightCache->depth(l, x, mCacheCursor, [&](const Vec3& y, std::size_t li, Vec3& exit) {
                return mShadow.nearField(y, p.lights[li], exit);
            });
        if (depth < 0) {
            double ul = 0.0;
            if constexpr (Estimator == ShadowEstimator::Lattice)
                ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(l)));
            depth = mShadow.depth(x, p.lights[l], ul);
        }
        sum += mPhaseE[l] * transmittanceOf(depth);
    }
    return sum;
}

/// p(cos θ)·E·T_l from a point light at the sample x (index space): its direction and
/// I / r² at x's world position, and a shadow ray that ends at the light (model.md §2).
/// The frame plan keeps the light cache off when a point light is present.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
Rgb RayMarcher<FieldT, Estimator, Cached>::pointLight(const Vec3& x, const Light& light, const SampleKey& key,
                                                     std::int64_t k, int l) {
    const MarchParams& p = mParams;
    const Light::Arrival a = light.at(p.geometry.indexToWorld.apply(x));
    double ul = 0.0;
    if constexpr (Estimator == ShadowEstimator::Lattice) ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, l));
    const double depth = mShadow.depthToward(x, p.geometry.worldToIndex.applyLinear(a.dir), a.distance, ul);
    return a.irradiance * henyeyGreenstein(p.g, dot(a.dir, mDir)) * transmittanceOf(depth);
}

template <class FieldT, ShadowEstimator Estimator, bool Cached>
Rgb RayMarcher<FieldT, Estimator, Cached>::transmittanceOf(double depth) const {
    const Rgb& s = mParams.sigmaT;
    if (mParams.greySigmaT) return Rgb(std::exp(-s.x * depth));
    return Rgb(std::exp(-s.x * depth), std::exp(-s.y * depth), std::exp(-s.z * depth));
}

}  // namespace vdbmarch
