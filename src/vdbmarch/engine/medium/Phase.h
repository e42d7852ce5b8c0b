#pragma once
/// @file Phase.h
/// Henyey–Greenstein phase function with model.md §3's sign convention.
#include <cmath>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

/// @brief p(cosθ) = (1 − g²) / (4π (1 + g² − 2 g cosθ)^{3/2}), cosθ = dot(light.dir, ω):
/// g > 0 favours light travelling on toward the camera (forward scattering).
inline double henyeyGreenstein(double g, double cosTheta) {
    const double denom = 1 + g * g - 2 * g * cosTheta;
    return (1 - g * g) / (4 * kPi * denom * std::sqrt(denom));
}

/// @brief max over cosθ of p: (1 + |g|) / (4π (1 − |g|)²).
inline double henyeyGreensteinMax(double g) {
    const double a = std::abs(g);
    return (1 + a) / (4 * kPi * (1 - a) * (1 - a));
}

}  // namespace vdbmarch
