#pragma once
/// @file ExpNeg.h
/// e^−x and 1 − e^−x for x ≥ 0, the exponentials of every camera step and shadow ray,
/// in IEEE double additions and multiplications only (the project builds with
/// -ffp-contract=off, so none is fused). Why not libm: glibc picks its exp and expm1 at
/// run time by CPU (an FMA variant where the CPU has FMA), and the variants may differ in
/// the last bit, so a frame split into tiles on farm nodes of different CPUs could differ
/// at the seams; these give the same bits on every x86-64 CPU. They are also inline, so a
/// step takes one evaluation instead of two calls. Accuracy: within 2 ulp of e^−x
/// (ExpNeg_test against long double), and 1 − e^−x relative to itself, also for tiny x.
#include <cstdint>
#include <cstring>

namespace vdbmarch {

namespace expneg_detail {

/// e^−r for |r| ≤ ln2/2 + 1e-9 by its Taylor series to r¹³ (the truncation is below
/// 4e-18 relative), evaluated by Horner's rule.
inline double expSmall(double r) {
    constexpr double c[14] = {1.0,
                              -1.0,
                              1.0 / 2,
                              -1.0 / 6,
                              1.0 / 24,
                              -1.0 / 120,
                              1.0 / 720,
                              -1.0 / 5040,
                              1.0 / 40320,
                              -1.0 / 362880,
                              1.0 / 3628800,
                              -1.0 / 39916800,
                              1.0 / 479001600,
                              -1.0 / 6227020800.0};
    double p = c[13];
    for (int n = 12; n >= 0; --n) p = p * r + c[n];
    return p;
}

/// 1 − e^−x for 0 ≤ x ≤ kSeriesEnd by its series x − x²/2 + x³/6 − …, to x¹⁵ (the
/// truncation is below 2e-19 relative), Horner's rule on the terms after x.
inline double absorbedSmall(double x) {
    constexpr double c[15] = {1.0,
                              -1.0 / 2,
                              1.0 / 6,
                              -1.0 / 24,
                              1.0 / 120,
                              -1.0 / 720,
                              1.0 / 5040,
                              -1.0 / 40320,
                              1.0 / 362880,
                              -1.0 / 3628800,
                              1.0 / 39916800,
                              -1.0 / 479001600,
                              1.0 / 6227020800.0,
                              -1.0 / 87178291200.0,
                              1.0 / 1307674368000.0};
    double p = c[14];
    for (int n = 13; n >= 0; --n) p = p * x + c[n];
    return p * x;
}

}  // namespace expneg_detail

/// Below this, 1 − e^−x is its own series (no cancellation); above it, 1 − e^−x loses at
/// most a bit to the subtraction (e^−x ≤ 0.71).
inline constexpr double kSeriesEnd = 0.34657359027997264;  // ln2 / 2

/// @brief e^−x for x ≥ 0 (and +∞): 0 past x = 708 (e^−708 ≈ 3e-308, below every
/// threshold the renderer uses), NaN for NaN.
inline double expNeg(double x) {
    if (!(x < 708.0)) return x != x ? x : 0.0;
    // x = k·ln2 + r, |r| ≤ ln2/2: k·ln2 in two parts (Cody and Waite), the high part with
    // trailing zero bits so that k times it is exact for k < 2¹¹.
    constexpr double kInvLn2 = 1.4426950408889634074, kLn2Hi = 6.93147180369123816490e-01,
                     kLn2Lo = 1.90821492927058770002e-10;
    const int k = int(x * kInvLn2 + 0.5);
    const double r = (x - k * kLn2Hi) - k * kLn2Lo;
    const std::uint64_t bits = std::uint64_t(1023 - k) << 52;  // 2^−k, k ≤ 1022: a normal number
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return expneg_detail::expSmall(r) * scale;
}

/// @brief e^−x and 1 − e^−x together (x ≥ 0), each accurate relative to itself: a camera
/// step's kept and absorbed fractions from one evaluation.
struct KeptAbsorbed {
    double kept, absorbed;
};
inline KeptAbsorbed keptAndAbsorbed(double x) {
    if (x < kSeriesEnd) {
        const double a = expneg_detail::absorbedSmall(x);
        return {1.0 - a, a};
    }
    const double kept = expNeg(x);
    return {kept, 1.0 - kept};
}

}  // namespace vdbmarch
