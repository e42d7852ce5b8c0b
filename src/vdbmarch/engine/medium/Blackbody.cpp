#include "vdbmarch/engine/medium/Blackbody.h"

#include <cmath>
#include <limits>

#include "vdbmarch/engine/medium/Cie1931.h"

namespace vdbmarch {

namespace {

/// Second radiation constant h·c / k_B, in m·K (CODATA 2018, exact from the SI).
constexpr double kC2 = 1.438776877e-2;
constexpr double kTableKelvin = 40000, kKnee = 2000;
constexpr int kTableRows = 8192;

/// XYZ to linear Rec.709 / sRGB primaries with the D65 white (IEC 61966-2-1).
constexpr double kXyzToRec709[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                       {-0.9692660, 1.8760108, 0.0415560},
                                       {0.0556434, -0.2040259, 1.0572252}};

/// Planck's law at wavelength λ relative to its value at λref = 830 nm: the scale cancels
/// in XYZ / Y, and the ratio neither overflows nor underflows where the absolute value
/// would (a few kelvin: e^{c2/λT} is far beyond double's range).
double planckRelative(double nm, double kelvin) {
    constexpr double ref = 830e-9;
    const double lambda = nm * 1e-9;
    const double a = kC2 / (lambda * kelvin), b = kC2 / (ref * kelvin);
    // (ref/λ)⁵ · (e^b − 1) / (e^a − 1) = (ref/λ)⁵ · e^{b−a} · (1 − e^{−b}) / (1 − e^{−a})
    return std::pow(ref / lambda, 5) * std::exp(b - a) * (-std::expm1(-b)) / (-std::expm1(-a));
}

Rgb normalizedColor(double kelvin) {
    double xyz[3] = {0, 0, 0};
    for (int i = 0; i < kCie1931Rows; ++i) {
        const CmfRow& r = kCie1931[i];
        // K = ∞: Rayleigh–Jeans, λ⁻⁴ (relative to 830 nm).
        const double p = std::isinf(kelvin) ? std::pow(830.0 / r.nm, 4) : planckRelative(r.nm, kelvin);
        xyz[0] += p * r.x;
        xyz[1] += p * r.y;
        xyz[2] += p * r.z;
    }
    Rgb out;
    for (int c = 0; c < 3; ++c) {
        const double v = (kXyzToRec709[c][0] * xyz[0] + kXyzToRec709[c][1] * xyz[1] + kXyzToRec709[c][2] * xyz[2]) / xyz[1];
        out[c] = std::max(v, 0.0);
    }
    return out;
}

double physicalFactor(double kelvin, BlackbodyMode mode) {
    if (mode == BlackbodyMode::Normalized) return 1.0;
    const double k = kelvin / 1000;
    return (k * k) * (k * k);
}

double qOf(double kelvin) { return kelvin / (kelvin + kKnee); }

}  // namespace

Rgb blackbodyColor(double kelvin, BlackbodyMode mode) {
    if (!(kelvin > 0)) return Rgb(0.0);
    return normalizedColor(kelvin) * physicalFactor(kelvin, mode);
}

BlackbodyTable::BlackbodyTable(BlackbodyMode mode) : mMode(mode), mRows(kTableRows) {
    const double qMax = qOf(kTableKelvin);
    for (int i = 0; i < kTableRows; ++i) {
        const double q = qMax * i / (kTableRows - 1);
        // Row 0 (K → 0⁺) holds the limit colour, read here at 1 K, where it has settled.
        const double kelvin = i == 0 ? 1.0 : kKnee * q / (1 - q);
        mRows[std::size_t(i)] = normalizedColor(kelvin);
    }
}

Rgb BlackbodyTable::operator()(double kelvin) const {
    if (!(kelvin > 0)) return Rgb(0.0);
    if (kelvin >= kTableKelvin) return blackbodyColor(kelvin, mMode);
    const double x = qOf(kelvin) / qOf(kTableKelvin) * (kTableRows - 1);
    const int i = std::min(static_cast<int>(x), kTableRows - 2);
    const double f = x - i;
    const Rgb& a = mRows[std::size_t(i)];
    const Rgb& b = mRows[std::size_t(i) + 1];
    return (a + (b - a) * f) * physicalFactor(kelvin, mMode);
}

}  // namespace vdbmarch
