#pragma once
/// @file StepSinks.h
/// Where a camera ray's steps go beyond the beauty (model.md §9), chosen once per frame as
/// the integrator's template argument: `LayerSink` keeps the terms apart, `DeepSink` groups
/// the steps into deep segments, `NoSink` (the beauty alone) compiles to nothing. Each
/// step reports the transmittance before and after it, L before and after, and its
/// in-scattered light per scene light; nothing here knows how they were computed.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/film/DeepSegments.h"
#include "vdbmarch/engine/film/RayLayers.h"

namespace vdbmarch {

/// What one scattering step added, light by light: T·albedo·(1 − e^−τ) are its weights
/// and lightIn[l] each light's p·E·T_l at the sample (the beauty's weights, the same bits).
struct ScatterWeights {
    const double* T;  ///< before the step
    const Rgb& albedo;
    const Rgb& absorbed;
    const std::vector<Rgb>& lightIn;
};

struct NoSink {
    void begin(std::size_t, double, double, double) {}
    void scattered(const ScatterWeights&) {}
    void terms(const Rgb&, const Rgb&) {}
    void stepped(double, std::int64_t, const double*, const double*, const double*, const double*) {}
    void end(const Rgb&, bool) {}
};

/// model.md §9's layers of one ray: per light, scatter, emission and Z.
class LayerSink : public NoSink {
public:
    void begin(std::size_t lights, double, double, double) { mLayers.reset(lights); }
    void scattered(const ScatterWeights& w) {
        for (std::size_t l = 0; l < w.lightIn.size(); ++l)
            for (int c = 0; c < 3; ++c) mLayers.light[l][c] += w.T[c] * w.albedo[c] * w.absorbed[c] * w.lightIn[l][c];
    }
    /// @brief A step's scattered and emitted parts, each already times T before it.
    void terms(const Rgb& scatter, const Rgb& emission) {
        mLayers.scatter += scatter;
        mLayers.emission += emission;
    }
    /// Z: the first step after which mean_rgb T is 0.5 or less.
    void stepped(double t, std::int64_t, const double*, const double* T, const double*, const double*) {
        if (mLayers.z == std::numeric_limits<double>::infinity() && (T[0] + T[1] + T[2]) / 3.0 <= 0.5) mLayers.z = t;
    }
    /// @brief The ray's L; `termsApart` is false where L is all scatter (no grid terms):
    /// then the scatter layer is that very sum, the same bits.
    void end(const Rgb& L, bool termsApart) {
        if (!termsApart) mLayers.scatter = L;
    }
    const RayLayers& layers() const { return mLayers; }

private:
    RayLayers mLayers;
};

/// model.md §9's deep segments of one ray: the steps that changed L or T.
class DeepSink : public NoSink {
public:
    explicit DeepSink(double maxOpacity) : mOpacity(maxOpacity) {}
    /// @brief A new ray whose steps lie at origin + (k + u)·h (a ray that misses has none).
    void begin(std::size_t, double origin, double h, double u) { mDeep.begin(origin, h, u, mOpacity); }
    void stepped(double, std::int64_t k, const double* Tb, const double* T, const double* Lb, const double* L) {
        if (T[0] == Tb[0] && T[1] == Tb[1] && T[2] == Tb[2] && L[0] == Lb[0] && L[1] == Lb[1] && L[2] == Lb[2]) return;
        const double dL[3] = {L[0] - Lb[0], L[1] - Lb[1], L[2] - Lb[2]};
        mDeep.add(k, Tb, T, dL);
    }
    const std::vector<DeepSegment>& segments() const { return mDeep.segments(); }

private:
    double mOpacity;
    DeepSegmenter mDeep;
};

/// Layers and deep segments both.
class LayerDeepSink {
public:
    explicit LayerDeepSink(double maxOpacity) : mDeep(maxOpacity) {}
    void begin(std::size_t lights, double origin, double h, double u) {
        mLayers.begin(lights, origin, h, u);
        mDeep.begin(lights, origin, h, u);
    }
    void scattered(const ScatterWeights& w) { mLayers.scattered(w); }
    void terms(const Rgb& scatter, const Rgb& emission) { mLayers.terms(scatter, emission); }
    void stepped(double t, std::int64_t k, const double* Tb, const double* T, const double* Lb, const double* L) {
        mLayers.stepped(t, k, Tb, T, Lb, L);
        mDeep.stepped(t, k, Tb, T, Lb, L);
    }
    void end(const Rgb& L, bool termsApart) { mLayers.end(L, termsApart); }
    const RayLayers& layers() const { return mLayers.layers(); }
    const std::vector<DeepSegment>& segments() const { return mDeep.segments(); }

private:
    LayerSink mLayers;
    DeepSink mDeep;
};

}  // namespace vdbmarch
