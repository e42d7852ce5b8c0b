#pragma once
/// @file OpticalDepth.h
/// How thick a medium looks at its size: the optical depth across it at a scene's σ, as
/// `info` prints it and a render's advice line uses it (docs/cli.md).
#include <cstdint>
#include <string>

namespace vdbmarch {

struct OpticalDepthAcross {
    double tau = 0;          ///< sigmaT × mean density × across
    double across = 0;       ///< world units: the cube root of the active voxels' world volume
    double meanDensity = 0;  ///< the mean active value times the density scale
};

/// @brief τ across a medium of `activeVoxels` voxels of `voxelVolume` world units³ each,
/// whose active values average `mean`, at the largest channel `sigmaT` of σa + σs.
OpticalDepthAcross opticalDepthAcross(double sigmaT, double densityScale, double mean, std::uint64_t activeVoxels,
                                      double voxelVolume);

/// @brief For τ ≫ 50 or ≪ 0.05 (too thick or thin to show the medium's shape) the line
/// naming the --density-scale that would give τ ≈ 2; otherwise "".
std::string densityScaleAdvice(double densityScale, const OpticalDepthAcross& depth);

}  // namespace vdbmarch
