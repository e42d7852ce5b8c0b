#pragma once
/// @file GridTerms.h
/// What the grids beyond the density add to a camera-ray step (model.md §8): the source
/// j = emission_scale · e · C, C the emission colour or the blackbody colour of the
/// temperature grid, and the colour grid's tint of σs. Each grid is read through its own
/// transform: a camera ray has an index-space ray per grid, all sharing t (world units).
/// Includes OpenVDB (through the fields).
#include <array>
#include <limits>

#include "vdbmarch/engine/field/openvdb/ColorField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"
#include "vdbmarch/engine/medium/Blackbody.h"

namespace vdbmarch {

/// The frame's extra grids and their constants; null members are absent grids.
struct GridTerms {
    const SparseField* emission = nullptr;
    bool emissionIsDensity = false;  ///< the density's own grid: its sample is reused
    const SparseField* temperature = nullptr;
    bool temperatureIsDensity = false;  ///< likewise
    const ColorField* color = nullptr;
    double emissionScale = 1;
    Rgb emissionColor{1.0};
    double temperatureScale = 1000, temperatureOffset = 0;
    const BlackbodyTable* blackbody = nullptr;  ///< set with a temperature grid

    bool emits() const { return emission != nullptr; }
};

/// Per-thread reads of the terms along one camera ray at a time (not thread-safe).
class GridTermSampler {
public:
    explicit GridTermSampler(const GridTerms& terms) : mTerms(terms) {
        if (terms.emission && !terms.emissionIsDensity) mEmission.emplace(terms.emission->sampler());
        if (terms.temperature && !terms.temperatureIsDensity) mTemperature.emplace(terms.temperature->sampler());
        if (terms.color)
            for (int c = 0; c < 3; ++c) mColor[std::size_t(c)].emplace(terms.color->channels[std::size_t(c)]);
    }

    /// @brief The index-space rays of the world ray eye + t·dir in each grid.
    void begin(const Vec3& eye, const Vec3& dir) {
        auto rayIn = [&](const Affine& w2i) { return Ray{w2i.apply(eye), w2i.applyLinear(dir)}; };
        if (mEmission) mEmissionRay = rayIn(mTerms.emission->geometry().worldToIndex);
        if (mTemperature) mTemperatureRay = rayIn(mTerms.temperature->geometry().worldToIndex);
        if (mTerms.color)
            for (int c = 0; c < 3; ++c) mColorRay[c] = rayIn(mTerms.color->channels[std::size_t(c)].worldToIndex());
    }

    /// @brief The emission grid's part of the camera ray (model.md §8's union): its clip to
    /// the grid's M in [0, ∞) and its spans there; false when the ray misses it.
    /// Where the emission is the density's own grid (or absent), the density's spans are its.
    bool emissionSpans(double& t0, double& t1, SpanList& out) const {
        if (!mEmission) return false;
        t0 = 0;
        t1 = std::numeric_limits<double>::infinity();
        const MediumGeometry& g = mTerms.emission->geometry();
        if (!clipToBox(mEmissionRay, g.boxLo, g.boxHi, t0, t1)) return false;
        mTerms.emission->spans(mEmissionRay, t0, t1, out);
        return !out.empty();
    }

    /// @brief j at the ray's t; `densityRaw` is the density's interpolated value there
    /// (before density_scale), which is e when the emission grid is the density's.
    Rgb source(double t, double densityRaw) {
        if (!mTerms.emission) return Rgb(0.0);
        const double e = mTerms.emissionIsDensity ? densityRaw : mEmission->density(mEmissionRay.at(t));
        if (!(e > 0)) return Rgb(0.0);
        const double s = mTerms.emissionScale * e;
        if (!mTerms.temperature) return mTerms.emissionColor * s;
        const double value = mTemperature ? mTemperature->density(mTemperatureRay.at(t)) : densityRaw;
        return (*mTerms.blackbody)(mTerms.temperatureScale * (value - mTerms.temperatureOffset)) * s;
    }

    /// @brief The scattering albedo at the ray's t: `albedo` tinted by the colour grid's
    /// c(x), each channel in [0, 1] (σt unchanged, so shadows are too), or as it is.
    Rgb albedo(double t, const Rgb& albedo) { return mTerms.color ? albedo * color(t) : albedo; }

    /// @brief The colour grid's c(x) at the ray's t, each channel in [0, 1].
    Rgb color(double t) {
        Rgb c;
        for (int i = 0; i < 3; ++i) c[i] = mColor[std::size_t(i)]->at(mColorRay[i].at(t));
        return c;
    }

private:
    const GridTerms& mTerms;
    std::optional<SparseField::Sampler> mEmission, mTemperature;
    std::array<std::optional<ColorChannel::Sampler>, 3> mColor;
    Ray mEmissionRay, mTemperatureRay, mColorRay[3];
};

}  // namespace vdbmarch
