#pragma once
/// @file Blackbody.h
/// The blackbody colour of model.md §8: Planck's spectral radiance at K kelvin integrated
/// against the CIE 1931 2° functions (Cie1931.h), to linear Rec.709 (D65) with Y = 1,
/// negative components set to 0; `physical` multiplies by (K / 1000)⁴.
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/Options.h"

namespace vdbmarch {

/// @brief B(K) computed from the table (95 wavelengths: not for a per-sample loop).
/// K ≤ 0 or NaN gives 0; K = +∞ the Rayleigh–Jeans limit's colour.
Rgb blackbodyColor(double kelvin, BlackbodyMode mode);

/// B(K) for the render's inner loop: the normalised colour tabulated over
/// q = K / (K + 2000 K) and blended linearly, the computed one beyond 40,000 K. Within
/// 2e-5 of blackbodyColor (relative to the largest channel) at any temperature:
/// tests/engine/medium/Blackbody_test.cpp.
class BlackbodyTable {
public:
    explicit BlackbodyTable(BlackbodyMode mode);
    Rgb operator()(double kelvin) const;

private:
    BlackbodyMode mMode;
    std::vector<Rgb> mRows;  // at q_i = i · qMax / (n − 1)
};

}  // namespace vdbmarch
