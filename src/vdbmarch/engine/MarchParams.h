#pragma once
/// @file MarchParams.h
/// Per-frame constants of the ray marcher, resolved once from the scene and the medium.
#include <cstdint>
#include <limits>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/light/LightSet.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

class SparseLightCache;
struct GridTerms;

struct MarchParams {
    MediumGeometry geometry;
    double h = 0;          ///< camera step, world units
    double hs = 0;         ///< shadow step, world units
    double minT = 1e-4;
    /// Shadow rays stop once σt,min·τ exceeds this (−ln min_T; ∞ when off), i.e. once no
    /// channel of T_l is above min_T (model.md §6).
    double shadowTauStop = 0;
    ShadowEstimator shadowEstimator = ShadowEstimator::Exact;
    double densityScale = 1;
    double g = 0;
    Rgb sigmaT;            ///< sigma_a + sigma_s
    double sigmaTMin = 0;  ///< its smallest channel
    Rgb albedo;            ///< sigma_s / sigma_t, 0 where sigma_t = 0
    bool greySigmaT = false;  ///< one exp() serves all three channels
    Rgb background;
    std::uint32_t seed = 0;
    LightSet lights;
    const SparseLightCache* lightCache = nullptr;  ///< set: shadow depths come from the cache where it has them
    /// Set: emission and colour grids (model.md §8) join each camera-ray step.
    const GridTerms* terms = nullptr;
    /// Keep the terms apart along each ray for model.md §9's layers (RayMarcher::layers()).
    bool splitTerms = false;
    /// > 0: group each camera ray's steps into model.md §9's deep segments, none more
    /// opaque than this (RayMarcher::deepSegments()).
    double deepOpacity = 0;

    /// @brief Resolves steps, coefficients and light directions (model.md §1–2, §6); the
    /// steps are in voxels of `stepVoxel` (model.md §8: the smallest voxel edge of the
    /// density and emission grids), 0 meaning the density's.
    static MarchParams fromSettings(const RenderSettings& scene, const MediumGeometry& geometry, double stepVoxel = 0);
};

}  // namespace vdbmarch
