#pragma once
/// @file Medium.h
/// The medium's optical properties (model.md §1, §3, §8): σt = σa + σs per unit density,
/// the single-scattering albedo, the phase function's g, the density scale, and the grid
/// terms (GridTerms.h: the source j and the colour's tint of σs) where the frame has them.
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct MediumSpec;
struct GridTerms;

struct Medium {
    double densityScale = 1;
    Rgb sigmaT;            ///< σa + σs
    double sigmaTMin = 0;  ///< its smallest channel: shadow rays stop on it (model.md §6)
    Rgb albedo;            ///< σs / σt, 0 where σt = 0
    double g = 0;          ///< Henyey–Greenstein asymmetry
    /// model.md §8's emission, temperature and colour grids; null when the frame has none.
    const GridTerms* terms = nullptr;
    /// σt the same in every channel: one exp() serves all three (Extinction.h).
    bool grey() const { return sigmaT.x == sigmaT.y && sigmaT.y == sigmaT.z; }

    static Medium fromSpec(const MediumSpec& spec);
};

}  // namespace vdbmarch
