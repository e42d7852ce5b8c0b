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
///
/// The method: x = (64k + j)·ln2/64 + r with |r| ≤ ln2/128, so e^−x = 2^−k · 2^(−j/64) ·
/// e^−r, the middle factor from a table (ExpNegTable.h, hi + lo) and e^−r = 1 + q(r) from a
/// degree-6 polynomial (truncation below 5e-18 relative to q). (The first version reduced
/// only by ln2, |r| ≤ ln2/2, and took the Taylor series to r¹³ by Horner's rule, with 1 − e^−x
/// a second series to x¹⁵: two chains of 13–15 dependent multiply-adds, the largest cost
/// of a camera step on the sphere.)
#include <cstdint>
#include <cstring>

#include "vdbmarch/core/ExpNegTable.h"

namespace vdbmarch {

namespace expneg_detail {

/// e^−r − 1 for |r| ≤ ln2/128 + 1e-9: −r + r²·s(r), s the series' next five terms in
/// Estrin's order (three short chains instead of one long one); −r is exact, so q is
/// accurate relative to itself.
/// A template so that core/lanes/LaneBodies.h evaluates the same expression on vectors.
template <class T>
[[gnu::always_inline]] inline T expm1Small(const T& r) {
    constexpr double c2 = 1.0 / 2, c3 = -1.0 / 6, c4 = 1.0 / 24, c5 = -1.0 / 120, c6 = 1.0 / 720;
    const T r2 = r * r;
    const T s = (c2 + c3 * r) + r2 * ((c4 + c5 * r) + r2 * c6);
    return r2 * s - r;
}

/// x = n·ln2/64 + r: n and r (Cody–Waite: ln2/64 in two parts, the high part with trailing
/// zero bits so that n times it is exact for n < 2²¹; x < 708 keeps n < 65536).
struct Reduced {
    int n;
    double r;
};
/// The reduction's constants, shared with the SIMD lanes (core/lanes/LaneBodies.h).
inline constexpr double k64InvLn2 = 92.332482616893656474;  // 64 / ln2
inline constexpr double kLn2Hi = 6.93147180369123816490e-01 / 64, kLn2Lo = 1.90821492927058770002e-10 / 64;
[[gnu::always_inline]] inline Reduced reduce(double x) {
    const int n = int(x * k64InvLn2 + 0.5);
    return {n, (x - n * kLn2Hi) - n * kLn2Lo};
}

/// 2^−k for 0 ≤ k ≤ 1022: a normal number, built from its bits.
[[gnu::always_inline]] inline double pow2Neg(int k) {
    const std::uint64_t bits = std::uint64_t(1023 - k) << 52;
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return scale;
}

}  // namespace expneg_detail

/// Below this, 1 − e^−x is formed from the table without the subtraction 1 − e^−x (no
/// cancellation); above it, 1 − e^−x loses at most a bit to the subtraction (e^−x ≤ 0.71).
inline constexpr double kSeriesEnd = 0.34657359027997264;  // ln2 / 2

/// @brief e^−x and 1 − e^−x together (x ≥ 0), each accurate relative to itself: a camera
/// step's kept and absorbed fractions from one evaluation.
struct KeptAbsorbed {
    double kept, absorbed;
};

namespace expneg_detail {

// The two bodies below, for 0 ≤ x < 708, are what core/Lanes.h's kernels evaluate lane by
// lane in SIMD, so the scalar and SIMD paths share them. Always inlined: a kernel file built
// for AVX2 must not emit an out-of-line copy the linker could hand to baseline callers.
[[gnu::always_inline]] inline double expNegFinite(double x) {
    const Reduced red = reduce(x);
    const Exp2Entry& t = kExp2Table[red.n & 63];
    const double q = expm1Small(red.r);
    return (t.hi + (t.lo + t.hi * q)) * pow2Neg(red.n >> 6);
}

[[gnu::always_inline]] inline KeptAbsorbed keptAbsorbedFinite(double x) {
    const Reduced red = reduce(x);
    const Exp2Entry& t = kExp2Table[red.n & 63];
    const double q = expm1Small(red.r);
    const double tail = t.lo + t.hi * q;  // e^−x · 2^k − t.hi
    const double kept = (t.hi + tail) * pow2Neg(red.n >> 6);
    // Below ln2/2 (k = 0): 1 − t.hi is exact (Sterbenz: t.hi ∈ [½, 1]), so the only
    // rounding that matters is the last subtraction's; for j = 0 it is exactly −q. Both
    // are formed, then one is picked: a select, which SIMD lanes can take.
    const double small = (1.0 - t.hi) - tail, large = 1.0 - kept;
    return {kept, x < kSeriesEnd ? small : large};
}

}  // namespace expneg_detail

/// @brief e^−x for x ≥ 0 (and +∞): 0 past x = 708 (e^−708 ≈ 3e-308, below every
/// threshold the renderer uses), NaN for NaN.
inline double expNeg(double x) {
    if (!(x < 708.0)) return x != x ? x : 0.0;
    return expneg_detail::expNegFinite(x);
}

/// @brief e^−x and 1 − e^−x together (x ≥ 0); see KeptAbsorbed.
inline KeptAbsorbed keptAndAbsorbed(double x) {
    if (!(x < 708.0)) return x != x ? KeptAbsorbed{x, x} : KeptAbsorbed{0.0, 1.0};
    return expneg_detail::keptAbsorbedFinite(x);
}

}  // namespace vdbmarch
