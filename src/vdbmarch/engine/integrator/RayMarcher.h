#pragma once
/// @file RayMarcher.h
/// The single-scattering estimator of model.md §5–6, §8–9: one step update over any field
/// that provides `sampler()` (density in index space) and `spans()` (where density may be
/// > 0); it never knows whether the field is sparse or dense. Every choice the frame
/// knows is a template argument, resolved once per frame (frame/KernelChoice.h): the
/// shadow estimator, whether a light cache answers first, and the FrameKind (grid terms,
/// grey σt, the sink of layers or deep segments), so no sample branches on them.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/Lanes.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/integrator/FrameKind.h"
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

/// A light cache approximates `exact` shadow rays only (frame/FramePlan.cpp refuses the rest).
template <class FieldT, ShadowEstimator Estimator, bool Cached = false, class Kind = PlainFrame>
class RayMarcher {
    static_assert(!Cached || Estimator == ShadowEstimator::Exact, "the light cache approximates exact shadow rays");
    using Extinction = typename Kind::Extinction;
    using Sink = typename Kind::Sink;

public:
    static constexpr bool kLayers = Kind::kLayers, kDeep = Kind::kDeep;
    /// A beauty frame without grid terms takes its steps kLanes at a time (BatchedSteps.h).
    static constexpr bool kBatched = !Kind::kTerms && !kLayers && !kDeep;

    /// `cache` with Cached, `deepOpacity` (> 0) with a deep sink; both fixed for the frame.
    RayMarcher(const FieldT& field, const MarchParams& params, const SparseLightCache* cache = nullptr,
               double deepOpacity = 0)
        : mField(field), mParams(params), mMedium(params.medium), mCache(cache), mSampler(field.sampler()),
          mShadow(field, params), mSink(makeSink(deepOpacity)), mPhaseE(params.lights.size()),
          mLightIn(params.lights.size()), mLanes(lanes::kernels()) {
        if constexpr (Kind::kTerms) mTerms.emplace(*params.medium.terms);
        if constexpr (kBatched) mBatchLightIn.resize(lanes::kLanes * params.lights.size());
        mUniformShortcut = mSampler.uniformTable() && params.geometry.interpolation != Interpolation::Nearest;
    }

    /// @brief Radiance and transmittance along the world ray eye + t·dir, |dir| = 1.
    Radiance radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key);

    /// @brief The last ray's sink: its layers and deep segments, as Kind's sink keeps them.
    const Sink& sink() const { return mSink; }

    MarchCounters counters() const { return {mSamples, mShadow.samples()}; }

private:
    static Sink makeSink(double deepOpacity) {
        if constexpr (Kind::kDeep) return Sink(deepOpacity);
        else return Sink();
    }
    bool findSpans(const Vec3& eye, const Vec3& dir, Ray& ray, double& t0, double& t1);
    /// Whether x lies in a uniform brick (UniformBrick.h), its value then mUniformValue:
    /// the trilinear interpolant of equal corners is that value bit for bit (a + (a − a)·f),
    /// so the sample needs no lookup. Asked once per brick the ray enters, and only where
    /// the sampler answers from a table and interpolation is trilinear.
    bool inUniformBrick(const Vec3& x) {
        return mUniformShortcut && inUniformBrick(floorInt(x.x), floorInt(x.y), floorInt(x.z));
    }
    /// The same for the x whose ⌊x⌋ is (i, j, k).
    bool inUniformBrick(int i, int j, int k) {
        if (!mUniformShortcut) return false;
        const BrickOrigin b = brickOf(i, j, k);
        if (!sameBrick(b, mUniformBrick)) {
            mUniformBrick = b;
            mUniformValue = mSampler.uniformDensity(i, j, k);
        }
        return mUniformValue > 0.0f;
    }
    bool step(const Ray& ray, double t, std::int64_t k, const SampleKey& key, double L[3], double T[3]);
    /// The steps at mBatch's first n lattice points, as n calls of step() would take them.
    bool stepBatch(const Ray& ray, int n, const SampleKey& key, double L[3], double T[3]);
    /// mBatch's density at its first n points (BatchedSteps.h).
    void batchDensities(const Ray& ray, int n);
    /// Light arriving at mBatch's active points before `end`, into mBatchLightIn.
    void batchLights(int end, const SampleKey& key);
    Rgb inscatter(const Vec3& x, const SampleKey& key, std::int64_t k);
    Rgb pointLight(const Vec3& x, const PointLight& light, const SampleKey& key, std::int64_t k);

    const FieldT& mField;
    const MarchParams& mParams;
    const Medium& mMedium;
    const SparseLightCache* mCache;
    typename FieldT::Sampler mSampler;
    ShadowTracer<FieldT, Estimator> mShadow;
    Sink mSink;
    SpanList mSpans;
    SpanList mEmissionSpans;
    std::optional<GridTermSampler> mTerms;  // with Kind::kTerms
    std::vector<Rgb> mPhaseE;  // p(cosθ_l)·E_l of the current camera ray (directional lights), by scene index
    std::vector<Rgb> mLightIn;  // each light's p·E·T_l at the current sample (inscatter)
    Vec3 mDir;                 // the current camera ray's world direction
    SparseLightCache::Cursor mCacheCursor;
    std::uint64_t mSamples = 0;
    bool mUniformShortcut = false;
    BrickOrigin mUniformBrick{{1, 1, 1}};  // not a brick origin: none asked yet
    float mUniformValue = 0.0f;
    double mFlatD = -1.0;  // the d of mFlatOptics (none yet)
    StepOptics mFlatOptics;

    // kBatched frames: one batch of steps, each array over its lanes (BatchedSteps.h).
    struct Batch {
        double t[lanes::kLanes];
        std::int64_t k[lanes::kLanes];
        Vec3 x[lanes::kLanes];
        std::array<int, 3> floorX[lanes::kLanes];  // ⌊x⌋: the density's cell, the bricks' and the cache's
        bool active[lanes::kLanes];  // d > 0
        bool cell[lanes::kLanes];    // the lane's value is the trilinear blend of `corners`
        lanes::TrilinearIn corners;
        alignas(64) double raw[lanes::kLanes];
        alignas(64) double tau[3][lanes::kLanes], kept[3][lanes::kLanes], absorbed[3][lanes::kLanes];
        alignas(64) double depth[3][lanes::kLanes], lightT[3][lanes::kLanes];
        double Tb[lanes::kLanes][3];  // T before each step
    };
    const lanes::Kernels& mLanes;
    Batch mBatch{};                    // zeroed: lanes past a short batch hold finite values
    std::vector<Rgb> mBatchLightIn;    // mLightIn of each lane, lane-major
};

template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
Radiance RayMarcher<FieldT, Estimator, Cached, Kind>::radiance(const Vec3& eye, const Vec3& dir, const SampleKey& key) {
    Radiance out;
    const MarchParams& p = mParams;
    mSink.begin(p.lights.size(), 0, p.h, 0);  // a ray that misses has no terms and no segments
    Ray ray;
    double t0, t1;
    if (!findSpans(eye, dir, ray, t0, t1)) return out;

    // The phase function depends only on the ray and a directional light: once per ray
    // (a point light's, per sample: inscatter).
    mDir = dir;
    for (const DirectionalLight& l : p.lights.directional)
        mPhaseE[l.index] = l.irradiance * henyeyGreenstein(mMedium.g, dot(l.dirWorld, dir));

    const double u = hashUniform(p.seed, key.pixel, key.sample, 0);
    mSink.begin(p.lights.size(), t0, p.h, u);
    double L[3] = {0, 0, 0}, T[3] = {1, 1, 1};
    if constexpr (kBatched) {
        int n = 0;
        const bool go = forEachStep(mSpans, t0, t1, p.h, u, [&](double t, std::int64_t k) {
            mBatch.t[n] = t;
            mBatch.k[n] = k;
            if (++n < lanes::kLanes) return true;
            n = 0;
            return stepBatch(ray, lanes::kLanes, key, L, T);
        });
        if (go && n > 0) stepBatch(ray, n, key, L, T);
    } else {
        forEachStep(mSpans, t0, t1, p.h, u, [&](double t, std::int64_t k) {
            const double Tb[3] = {T[0], T[1], T[2]}, Lb[3] = {L[0], L[1], L[2]};
            const bool go = step(ray, t, k, key, L, T);
            mSink.stepped(t, k, Tb, T, Lb, L);
            return go;
        });
    }
    out.L = Rgb(L[0], L[1], L[2]);
    out.T = Rgb(T[0], T[1], T[2]);
    mSink.end(out.L, Kind::kTerms);
    return out;
}

/// The one step (model.md §6, §8) at t = the k-th lattice point of the camera ray: σt·d
/// absorbs, the in-scattered light (tinted by the colour grid) and the source j add
///   L += T·(albedo·(1 − e^−τ)·in + j·w),  w = (1 − e^−τ) / (σt d), or h where σt d = 0
/// (exact for a constant medium and source over the step), then T *= e^−τ. Without grid
/// terms the sum is L += T·albedo·(1 − e^−τ)·in, in that order (the bits of frames
/// without terms are those they always had). Returns false once T < min_T (§6).
template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
bool RayMarcher<FieldT, Estimator, Cached, Kind>::step(const Ray& ray, double t, std::int64_t k, const SampleKey& key,
                                                       double L[3], double T[3]) {
    const MarchParams& p = mParams;
    const Vec3 x = ray.at(t);
    const bool flat = inUniformBrick(x);
    const double raw = flat ? double(mUniformValue) : mSampler.density(x);
    const double d = raw * mMedium.densityScale;
    ++mSamples;
    Rgb j(0.0);
    if constexpr (Kind::kTerms) j = mTerms->source(t, raw);
    if (!(d > 0)) {
        // Emission where there is no density (model.md §8's union of supports).
        if constexpr (Kind::kTerms) {
            Rgb emitted;
            for (int c = 0; c < 3; ++c) {
                emitted[c] = T[c] * j[c] * p.h;
                L[c] += emitted[c];
            }
            if constexpr (Kind::kLayers) mSink.terms(Rgb(0.0), emitted);
        }
        return true;
    }
    const Rgb in = inscatter(x, key, k);
    Rgb albedo = mMedium.albedo;
    if constexpr (Kind::kTerms) albedo = mTerms->albedo(t, albedo);
    // A uniform brick's steps share one d, so its optics are computed once (the same
    // function of the same value: the same bits).
    if (flat && !(d == mFlatD)) {
        mFlatOptics = Extinction::step(mMedium, d, p.h);
        mFlatD = d;
    }
    const StepOptics o = flat ? mFlatOptics : Extinction::step(mMedium, d, p.h);
    if constexpr (Kind::kLayers) mSink.scattered(ScatterWeights{T, albedo, o.absorbed, mLightIn});
    if constexpr (Kind::kTerms) {
        Rgb scatter, emitted;
        for (int c = 0; c < 3; ++c) {
            const double w = o.sigma[c] > 0 ? o.absorbed[c] / o.sigma[c] : p.h;
            const double s = albedo[c] * o.absorbed[c] * in[c], e = j[c] * w;
            if constexpr (Kind::kLayers) {
                scatter[c] = T[c] * s;
                emitted[c] = T[c] * e;
            }
            L[c] += T[c] * (s + e);
            T[c] *= o.kept[c];
        }
        if constexpr (Kind::kLayers) mSink.terms(scatter, emitted);
    } else {
        for (int c = 0; c < 3; ++c) {
            L[c] += T[c] * albedo[c] * o.absorbed[c] * in[c];
            T[c] *= o.kept[c];
        }
    }
    return !(std::max(T[0], std::max(T[1], T[2])) < p.minT);
}

/// The camera ray's index-space ray, its range [t0, t1] and its spans (mSpans): the
/// density's, and with model.md §8's emission the hull and union with the emission's.
/// False when there is nothing to march.
template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
bool RayMarcher<FieldT, Estimator, Cached, Kind>::findSpans(const Vec3& eye, const Vec3& dir, Ray& ray, double& t0,
                                                            double& t1) {
    const MediumGeometry& g = mParams.geometry;
    ray = Ray{g.worldToIndex.apply(eye), g.worldToIndex.applyLinear(dir)};
    t0 = 0;
    t1 = std::numeric_limits<double>::infinity();
    const bool inDensity = clipToBox(ray, g.boxLo, g.boxHi, t0, t1);
    if (inDensity) mField.spans(ray, t0, t1, mSpans);
    else mSpans.clear();
    if constexpr (Kind::kTerms) {
        // model.md §8: the medium is the union of the density's and the emission's
        // supports; [t0, t1] is the hull of both clips and the spans their union.
        mTerms->begin(eye, dir);
        double e0, e1;
        if (mTerms->emissionSpans(e0, e1, mEmissionSpans)) {
            t0 = inDensity ? std::min(t0, e0) : e0;
            t1 = inDensity ? std::max(t1, e1) : e1;
            mSpans.insert(mSpans.end(), mEmissionSpans.begin(), mEmissionSpans.end());
            sortAndMerge(mSpans);
        }
    }
    return !mSpans.empty();
}

/// Σ_l p(cos θ_l)·E_l·T_l(x): light arriving at the k-th sample x of the camera ray, each
/// type of light in its own loop, each light's share kept at its scene index and summed
/// in the scene's order.
template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
Rgb RayMarcher<FieldT, Estimator, Cached, Kind>::inscatter(const Vec3& x, const SampleKey& key, std::int64_t k) {
    const MarchParams& p = mParams;
    for (std::size_t d = 0; d < p.lights.directional.size(); ++d) {
        const DirectionalLight& l = p.lights.directional[d];
        // Negative: no cache, or none here (a brick it left to exact shadow rays). The
        // cache holds the directional lights, in their order.
        double depth = -1.0;
        if constexpr (Cached)
            depth = mCache->depth(d, x, mCacheCursor, [&](const Vec3& y, std::size_t li, Vec3& exit) {
                return mShadow.nearField(y, p.lights.directional[li], exit);
            });
        if (depth < 0) {
            double ul = 0.0;
            if constexpr (Estimator == ShadowEstimator::Lattice)
                ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(l.index)));
            depth = mShadow.depth(x, l, ul);
        }
        mLightIn[l.index] = mPhaseE[l.index] * Extinction::transmittance(mMedium, depth);
    }
    for (const PointLight& l : p.lights.point) mLightIn[l.index] = pointLight(x, l, key, k);
    Rgb sum(0.0);
    for (const Rgb& in : mLightIn) sum += in;
    return sum;
}

/// p(cos θ)·E·T_l from a point light at the sample x (index space): its direction and
/// I / r² at x's world position, and a shadow ray that ends at the light (model.md §2).
/// The frame plan keeps the light cache off when a point light is present.
template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
Rgb RayMarcher<FieldT, Estimator, Cached, Kind>::pointLight(const Vec3& x, const PointLight& light,
                                                            const SampleKey& key, std::int64_t k) {
    const MarchParams& p = mParams;
    const PointLight::Arrival a = light.at(p.geometry.indexToWorld.apply(x));
    double ul = 0.0;
    if constexpr (Estimator == ShadowEstimator::Lattice)
        ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(k, int(light.index)));
    const double depth = mShadow.depthToward(x, p.geometry.worldToIndex.applyLinear(a.dir), a.distance, ul);
    return a.irradiance * henyeyGreenstein(mMedium.g, dot(a.dir, mDir)) * Extinction::transmittance(mMedium, depth);
}

}  // namespace vdbmarch

#include "vdbmarch/engine/integrator/BatchedSteps.h"
