#pragma once
/// @file ReferencePhase.h
/// model.md §3 written out for the tests, so closed forms never lean on the product's
/// own phase function: p(cosθ) = (1 − g²) / (4π (1 + g² − 2g cosθ)^{3/2}).
#include <cmath>

namespace vdbmarch::test {

inline constexpr double kPiRef = 3.14159265358979323846;

inline double hgReference(double g, double cosTheta) {
    return (1 - g * g) / (4 * kPiRef * std::pow(1 + g * g - 2 * g * cosTheta, 1.5));
}

}  // namespace vdbmarch::test
