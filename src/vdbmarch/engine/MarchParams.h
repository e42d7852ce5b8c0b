#pragma once
/// @file MarchParams.h
/// Per-frame constants of the ray marcher, resolved once from the scene and the medium.
#include <cstdint>
#include <limits>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/light/LightSet.h"
#include "vdbmarch/engine/medium/Medium.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

/// The per-frame constants every camera and shadow ray of a frame shares, made once from
/// the scene and the medium (fromSettings) and never changed after: the marchers hold it
/// by const reference from many threads.
struct MarchParams {
    MediumGeometry geometry;
    double h = 0;          ///< camera step, world units
    double hs = 0;         ///< shadow step, world units
    double minT = 1e-4;
    /// Shadow rays stop once σt,min·τ exceeds this (−ln min_T; ∞ when off), i.e. once no
    /// channel of T_l is above min_T (model.md §6).
    double shadowTauStop = 0;
    ShadowEstimator shadowEstimator = ShadowEstimator::Exact;
    Medium medium;
    Rgb background;
    std::uint32_t seed = 0;
    LightSet lights;

    /// @brief Resolves steps, coefficients and light directions (model.md §1–2, §6); the
    /// steps are in voxels of `stepVoxel` (model.md §8: the smallest voxel edge of the
    /// density and emission grids), 0 meaning the density's; `terms` are the frame's grid
    /// terms (model.md §8), if it has any.
    static MarchParams fromSettings(const RenderSettings& scene, const MediumGeometry& geometry, double stepVoxel = 0,
                                    const GridTerms* terms = nullptr);
};

}  // namespace vdbmarch
