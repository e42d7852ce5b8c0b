#pragma once
/// @file LaneBodies.h
/// The kernels of Lanes.h, written once and compiled once per instruction set by the
/// files beside this one, each inside its own namespace LANES_NAMESPACE. They use GCC's
/// vector types, so every operation is one SIMD operation over the kLanes lanes, whatever
/// the set (SSE2 takes four instructions where AVX-512 takes one). Each is the scalar
/// code's operation in the scalar code's order: trilinear() (Trilinear.h) and expNeg /
/// keptAndAbsorbed (ExpNeg.h: reduce, the table, expm1Small, pow2Neg), their special
/// cases (x ≥ 708, NaN) as selects; core/Lanes_test checks the bits against them.
/// Nothing here may be emitted out of line under a shared name (the linker could hand
/// an AVX-512 copy to a baseline caller): the helpers are always inlined.
// The helpers (and ExpNeg.h's expm1Small) pass vectors by value but are always inlined:
// no call, so no ABI to keep.
#pragma GCC diagnostic ignored "-Wpsabi"

#include <cstdint>
#include <cstring>

#include "vdbmarch/core/ExpNeg.h"
#include "vdbmarch/core/Lanes.h"

#ifndef LANES_NAMESPACE
#error "LANES_NAMESPACE names the instruction set this file is compiled for"
#endif

namespace vdbmarch::lanes::LANES_NAMESPACE {
namespace {

using VD = double __attribute__((vector_size(8 * kLanes)));
using VL = std::int64_t __attribute__((vector_size(8 * kLanes)));
using VF = float __attribute__((vector_size(4 * kLanes)));
using VI = std::int32_t __attribute__((vector_size(4 * kLanes)));

[[gnu::always_inline]] inline VD load(const double* p) {
    VD v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline VD loadWide(const float* p) {
    VF v;
    std::memcpy(&v, p, sizeof v);
    return __builtin_convertvector(v, VD);
}
[[gnu::always_inline]] inline void store(double* p, const VD& v) { std::memcpy(p, &v, sizeof v); }

/// a + (b − a)·f with a, b floats widened to double, as trilinear() forms it.
[[gnu::always_inline]] inline VD lerp(const VD& a, const VD& b, const VD& f) { return a + (b - a) * f; }

/// expNeg's and keptAndAbsorbed's common part for 0 ≤ x < 708 (ExpNeg.h's reduce, table,
/// expm1Small and pow2Neg): the table entry t, the tail t.lo + t.hi·q and 2^−k.
struct Reduced {
    VD hi, tail, scale;
};
[[gnu::always_inline]] inline Reduced reduce(const VD& x) {
    using namespace expneg_detail;
    const VI n = __builtin_convertvector(x * k64InvLn2 + 0.5, VI);  // truncation, as int(·)
    const VD nd = __builtin_convertvector(n, VD);
    const VD r = (x - nd * kLn2Hi) - nd * kLn2Lo;
    VD hi, lo;
    for (int i = 0; i < kLanes; ++i) {
        const Exp2Entry& t = kExp2Table[n[i] & 63];
        hi[i] = t.hi;
        lo[i] = t.lo;
    }
    const VD q = expm1Small(r);
    const VL bits = __builtin_convertvector(1023 - (n >> 6), VL) << 52;
    VD scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return {hi, lo + hi * q, scale};
}

}  // namespace

void trilinear(const TrilinearIn& in, double* out) {
    VD v[8];
    for (int c = 0; c < 8; ++c) v[c] = loadWide(in.v[c]);
    const VD fx = load(in.f[0]), fy = load(in.f[1]), fz = load(in.f[2]);
    const VD z00 = lerp(v[0], v[1], fz), z01 = lerp(v[2], v[3], fz);
    const VD z10 = lerp(v[4], v[5], fz), z11 = lerp(v[6], v[7], fz);
    const VD y0 = lerp(z00, z01, fy), y1 = lerp(z10, z11, fy);
    store(out, lerp(y0, y1, fx));
}

void keptAbsorbed(const double* x, double* kept, double* absorbed) {
    const VD xv = load(x);
    const VL finite = xv < 708.0, nan = xv != xv, small = xv < kSeriesEnd;
    const Reduced e = reduce(finite ? xv : VD{});
    const VD k = (e.hi + e.tail) * e.scale;
    const VD a = small ? (1.0 - e.hi) - e.tail : 1.0 - k;
    store(kept, finite ? k : (nan ? xv : VD{}));
    store(absorbed, finite ? a : (nan ? xv : VD{} + 1.0));
}

void expNeg(const double* x, double* out) {
    const VD xv = load(x);
    const VL finite = xv < 708.0, nan = xv != xv;
    const Reduced e = reduce(finite ? xv : VD{});
    store(out, finite ? (e.hi + e.tail) * e.scale : (nan ? xv : VD{}));
}

}  // namespace vdbmarch::lanes::LANES_NAMESPACE
