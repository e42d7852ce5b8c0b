/// @file Lanes_test.cpp
/// The SIMD kernels of core/Lanes.h give the scalar functions' bits, lane for lane, at
/// every instruction set this CPU runs: e^−x and 1 − e^−x (ExpNeg.h) at random x, at
/// every end of the table's intervals and at the special values, and trilinear blends
/// (Trilinear.h) of random corners. This is what lets a tile rendered on an AVX-512 node
/// merge with one from a baseline node (tests/cli/SamePixelsOnEveryCpu_test.cpp renders
/// under each level). Consistency, not accuracy: ExpNeg_test checks the scalar values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "vdbmarch/core/ExpNeg.h"
#include "vdbmarch/core/Lanes.h"
#include "vdbmarch/engine/field/Trilinear.h"

namespace vdbmarch::lanes {
namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every x the exponentials are checked at: random over the renderer's range, the
/// reduction's interval ends, and the special values.
std::vector<double> exponents() {
    std::vector<double> xs;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> wide(0.0, 720.0), narrow(0.0, 1.0), tiny(0.0, 1e-6);
    for (int i = 0; i < 60000; ++i) xs.push_back(i % 3 == 0 ? wide(rng) : i % 3 == 1 ? narrow(rng) : tiny(rng));
    for (int n = 0; n < 65400; ++n) xs.push_back((n + 0.5) * (0.69314718055994530942 / 64));
    const double inf = std::numeric_limits<double>::infinity();
    for (const double x : {0.0, 5e-324, 1e-300, kSeriesEnd, std::nextafter(kSeriesEnd, 0.0), 707.99, 708.0, 709.0,
                           1e300, inf, std::nan("")})
        xs.push_back(x);
    while (xs.size() % kLanes) xs.push_back(1.0);
    return xs;
}

/// The levels this CPU runs; the baseline always.
std::vector<const Kernels*> levels() {
    std::vector<const Kernels*> out;
    for (const Level l : {Level::Baseline, Level::Avx2, Level::Avx512})
        if (const Kernels* k = kernelsFor(l)) out.push_back(k);
    return out;
}

TEST(Lanes, ExponentialsAreTheScalarBitsAtEveryLevel) {
    const std::vector<double> xs = exponents();
    for (const Kernels* k : levels()) {
        SCOPED_TRACE(levelName(k->level));
        std::size_t differ = 0;
        for (std::size_t s = 0; s < xs.size(); s += kLanes) {
            double e[kLanes], kept[kLanes], absorbed[kLanes];
            k->expNeg(&xs[s], e);
            k->keptAbsorbed(&xs[s], kept, absorbed);
            for (int i = 0; i < kLanes; ++i) {
                const double x = xs[s + i];
                const KeptAbsorbed want = keptAndAbsorbed(x);
                differ += !sameBits(e[i], expNeg(x)) + !sameBits(kept[i], want.kept) +
                          !sameBits(absorbed[i], want.absorbed);
            }
        }
        EXPECT_EQ(differ, 0u) << "of " << 3 * xs.size() << " values";
    }
}

TEST(Lanes, TrilinearIsTheScalarBitsAtEveryLevel) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<float> value(-2.0f, 40.0f);
    std::uniform_real_distribution<double> fraction(0.0, 1.0);
    for (const Kernels* k : levels()) {
        SCOPED_TRACE(levelName(k->level));
        std::size_t differ = 0;
        for (int trial = 0; trial < 20000; ++trial) {
            TrilinearIn in;
            for (int i = 0; i < kLanes; ++i) {
                for (int c = 0; c < 8; ++c) in.v[c][i] = trial % 5 == 0 ? 3.25f : value(rng);  // some uniform cells
                for (int a = 0; a < 3; ++a) in.f[a][i] = fraction(rng);
            }
            double out[kLanes];
            k->trilinear(in, out);
            for (int i = 0; i < kLanes; ++i) {
                float v[8];
                for (int c = 0; c < 8; ++c) v[c] = in.v[c][i];
                differ += !sameBits(out[i], trilinear(v, in.f[0][i], in.f[1][i], in.f[2][i]));
            }
        }
        EXPECT_EQ(differ, 0u);
    }
}

TEST(Lanes, TheChosenLevelIsOneTheCpuRuns) {
    EXPECT_NE(kernelsFor(kernels().level), nullptr);
    EXPECT_STRNE(levelName(kernels().level), "");
}

}  // namespace
}  // namespace vdbmarch::lanes
