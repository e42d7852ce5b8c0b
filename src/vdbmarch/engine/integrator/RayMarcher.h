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
#include "vdbmarch/engine/film/DeepSegments.h"
#include "vdbmarch/engine/film/RayLayers.h"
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
          mPhaseE(params.lights.size()), mLightIn(params.lights.size()) {
        if (params.terms) mTerms.emplace(*params.terms);
    }

    /// @brief Radiance and transmittance along the world ray eye + t·dir, |dir| = 1.
    Radiance radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key);

    /// @brief The last ray's terms apart; filled only with MarchParams::splitTerms.
    const RayLayers& layers() const { return mLayers; }
    /// @brief The last ray's deep segments; filled only with MarchParams::deepOpacity > 0.
    const std::vector<DeepSegment>& deepSegments() const { return mDeep.segments(); }

    MarchCounters counters() const { return {mSamples, mShadow.samples()}; }

private:
    bool findSpans(const Vec3& eye, const Vec3& dir, Ray& ray, double& t0, double& t1);
    bool termStep(double t, const Vec3& x, double raw, double d, const SampleKey& key, std::int64_t k, double L[3],
                  double T[3]);
    Rgb inscatter(const Vec3& x, const SampleKey& key, std::int64_t k);
    Rgb pointLight(const Vec3& x, const PointLight& light, const SampleKey& key, std::int64_t k);
    Rgb transmittanceOf(double opticalDepthPerSigma) const;
    void addLightLayers(const double T[3], const Rgb& albedo, const Rgb& absorbed);
    void noteDepth(double t, const double T[3]);

    const FieldT& mField;
    const MarchParams& mParams;
    typename FieldT::Sampler mSampler;
    ShadowTracer<FieldT, Estimator> mShadow;
    SpanList mSpans;
    SpanList mEmissionSpans;
    std::optional<GridTermSampler> mTerms;  // set when the frame has grid terms
    std::vector<Rgb> mPhaseE;  // p(cosθ_l)·E_l of the current camera ray (directional lights), by scene index
    std::vector<Rgb> mLightIn;  // each light's p·E·T_l at the current sample (inscatter)
    RayLayers mLayers;
    DeepSegmenter mDeep;
    Vec3 mDir;                 // the current camera ray's world direction
    SparseLightCache::Cursor mCacheCursor;
    std::uint64_t mSamples = 0;
};

template <class FieldT, ShadowEstimator Estimator, bool Cached>
Radiance RayMarcher<FieldT, Estimator, Cached>::radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key) {
    Radiance out;
    const MarchParams& p = mParams;
    if (p.splitTerms) mLayers.reset(p.lights.size());
    if (p.deepOpacity > 0) mDeep.begin(0, p.h, 0, p.deepOpacity);  // a ray that misses has none
    Ray ray;
    double t0, t1;
    if (!findSpans(eye, dir, ray, t0, t1)) return out;

    // The phase function depends only on the ray and a directional light: once per ray
    // (a point light's, per sample: inscatter).
    mDir = dir;
    for (const DirectionalLight& l : p.lights.directional)
        mPhaseE[l.index] = l.irradiance * henyeyGreenstein(p.g, dot(l.dirWorld, dir));

    const double u = hashUniform(p.seed, key.pixel, key.sample, 0);
    const double h = p.h;
    double L[3] = {0, 0, 0}, T[3] = {1, 1, 1};
    auto step = [&](double t, std::int64_t k) {
        const Vec3 x = ray.at(t);
        const double raw = mSampler.density(x);
        const double d = raw * p.densityScale;
        ++mSamples;
        if (mTerms) return termStep(t, x, raw, d, key, k, L, T);
        if (!(d > 0)) return true;
        const Rgb in = inscatter(x, key, k);
        if (p.greySigmaT) {
            const double tau = p.sigmaT[0] * d * h, absorbed = -std::expm1(-tau), kept = std::exp(-tau);
            if (p.splitTerms) addLightLayers(T, p.albedo, Rgb(absorbed));
            for (int c = 0; c < 3; ++c) {
                L[c] += T[c] * p.albedo[c] * absorbed * in[c];
                T[c] *= kept;
            }
        } else {
            if (p.splitTerms) {
                const Rgb tau = p.sigmaT * (d * h);
                addLightLayers(T, p.albedo, Rgb(-std::expm1(-tau.x), -std::expm1(-tau.y), -std::expm1(-tau.z)));
            }
            for (int c = 0; c < 3; ++c) {
                const double tau = p.sigmaT[c] * d * h;
                L[c] += T[c] * p.albedo[c] * -std::expm1(-tau) * in[c];
                T[c] *= std::exp(-tau);
            }
        }
        if (p.splitTerms) noteDepth(t, T);
        // Early termination (model.md §6).
        return !(std::max(T[0], std::max(T[1], T[2])) < p.minT);
    };
    if (p.deepOpacity > 0) {
        // model.md §9: the steps that changed L or T, grouped into deep segments.
        mDeep.begin(t0, h, u, p.deepOpacity);
        forEachStep(mSpans, t0, t1, h, u, [&](double t, std::int64_t k) {
            const double Tb[3] = {T[0], T[1], T[2]}, Lb[3] = {L[0], L[1], L[2]};
            const bool go = step(t, k);
            if (T[0] != Tb[0] || T[1] != Tb[1] || T[2] != Tb[2] || L[0] != Lb[0] || L[1] != Lb[1] || L[2] != Lb[2]) {
                const double dL[3] = {L[0] - Lb[0], L[1] - Lb[1], L[2] - Lb[2]};
                mDeep.add(k, Tb, T, dL);
            }
            return go;
        });
    } else {
        forEachStep(mSpans, t0, t1, h, u, step);
    }
    out.L = Rgb(L[0], L[1], L[2]);
    out.T = Rgb(T[0], T[1], T[2]);
    // Without grid terms, L is all scatter: the very same sum, so the same bits.
    if (p.splitTerms && !mTerms) mLayers.scatter = out.L;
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
        if (p.splitTerms)
            for (int c = 0; c < 3; ++c) mLayers.emission[c] += T[c] * j[c] * p.h;
        return true;
    }
    const Rgb in = inscatter(x, key, k);
    const Rgb albedo = p.terms->color ? p.albedo * mTerms->color(t) : p.albedo;
    if (p.greySigmaT) {
        const double st = p.sigmaT[0] * d, tau = st * p.h, absorbed = -std::expm1(-tau), kept = std::exp(-tau);
        const double w = st > 0 ? absorbed / st : p.h;
        if (p.splitTerms) {
            addLightLayers(T, albedo, Rgb(absorbed));
            for (int c = 0; c < 3; ++c) {
                mLayers.scatter[c] += T[c] * (albedo[c] * absorbed * in[c]);
                mLayers.emission[c] += T[c] * (j[c] * w);
            }
        }
        for (int c = 0; c < 3; ++c) {
            L[c] += T[c] * (albedo[c] * absorbed * in[c] + j[c] * w);
            T[c] *= kept;
        }
    } else {
        if (p.splitTerms) {
            Rgb absorbed, w;
            for (int c = 0; c < 3; ++c) {
                const double st = p.sigmaT[c] * d;
                absorbed[c] = -std::expm1(-st * p.h);
                w[c] = st > 0 ? absorbed[c] / st : p.h;
                mLayers.scatter[c] += T[c] * (albedo[c] * absorbed[c] * in[c]);
                mLayers.emission[c] += T[c] * (j[c] * w[c]);
            }
            addLightLayers(T, albedo, absorbed);
        }
        for (int c = 0; c < 3; ++c) {
            const double st = p.sigmaT[c] * d, tau = st * p.h, absorbed = -std::expm1(-tau);
            L[c] += T[c] * (albedo[c] * absorbed * in[c] + j[c] * (st > 0 ? absorbed / st : p.h));
            T[c] *= std::exp(-tau);
        }
    }
    if (p.splitTerms) noteDepth(t, T);
    return !(std::max(T[0], std::max(T[1], T[2])) < p.minT);
}

/// Σ_l p(cos θ_l)·E_l·T_l(x): light arriving at the k-th sample x of the camera ray, each
/// type of light in its own loop, each light's share kept at its scene index and summed
/// in the scene's order.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
Rgb RayMarcher<FieldT, Estimator, Cached>::inscatter(const Vec3& x, const SampleKey& key, std::int64_t k) {
    const MarchParams& p = mParams;
    for (std::size_t d = 0; d < p.lights.directional.size(); ++d) {
        const DirectionalLight& l = p.lights.directional[d];
        // Negative: no cache, or none here (a brick it left to exact shadow rays). The
        // cache holds the directional lights, in their order.
        double depth = -1.0;
        if constexpr (Cached)
            depth = p.lightCache->depth(d, x, mCacheCursor, [&](const Vec3& y, std::size_t li, Vec3& exit) {
                return mShadow.nearField(y, p.lights.directional[li], exit);
            });
        if (depth < 0) {
            double ul = 0.0;
            if constexpr (Estimator == ShadowEstimator::Lattice)
                ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(l.index)));
            depth = mShadow.depth(x, l, ul);
        }
        mLightIn[l.index] = mPhaseE[l.index] * transmittanceOf(depth);
    }
    for (const PointLight& l : p.lights.point) mLightIn[l.index] = pointLight(x, l, key, k);
    Rgb sum(0.0);
    for (const Rgb& in : mLightIn) sum += in;
    return sum;
}

/// Each light's share of a step's in-scattered term, T·albedo·(1 − e^−τ)·(p E T_l), with
/// the T before the step: the weights of L itself, light by light.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
void RayMarcher<FieldT, Estimator, Cached>::addLightLayers(const double T[3], const Rgb& albedo, const Rgb& absorbed) {
    for (std::size_t l = 0; l < mLightIn.size(); ++l)
        for (int c = 0; c < 3; ++c) mLayers.light[l][c] += T[c] * albedo[c] * absorbed[c] * mLightIn[l][c];
}

/// model.md §9's Z: the first step t after which mean_rgb T is 0.5 or less.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
void RayMarcher<FieldT, Estimator, Cached>::noteDepth(double t, const double T[3]) {
    if (mLayers.z == std::numeric_limits<double>::infinity() && (T[0] + T[1] + T[2]) / 3.0 <= 0.5) mLayers.z = t;
}

/// p(cos θ)·E·T_l from a point light at the sample x (index space): its direction and
/// I / r² at x's world position, and a shadow ray that ends at the light (model.md §2).
/// The frame plan keeps the light cache off when a point light is present.
template <class FieldT, ShadowEstimator Estimator, bool Cached>
Rgb RayMarcher<FieldT, Estimator, Cached>::pointLight(const Vec3& x, const PointLight& light, const SampleKey& key,
                                                     std::int64_t k) {
    const MarchParams& p = mParams;
    const PointLight::Arrival a = light.at(p.geometry.indexToWorld.apply(x));
    double ul = 0.0;
    if constexpr (Estimator == ShadowEstimator::Lattice)
        ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(light.index)));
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
