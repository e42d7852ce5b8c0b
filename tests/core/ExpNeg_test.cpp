/// @file ExpNeg_test.cpp
/// The project's own exponentials (core/ExpNeg.h) against long double libm (64-bit
/// mantissa: an independent, more precise computation): e^−x within 2 ulp over the whole
/// range (and at every end of the table's intervals) a renderer meets, 1 − e^−x within 2 ulp relative to itself down to tiny x, and
/// the exact values at 0 and past the range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "vdbmarch/core/ExpNeg.h"

namespace vdbmarch {
namespace {

/// |got − want| in units of the last place of want (a double).
double ulps(double got, long double want) {
    const double w = double(want);
    const double ulp = std::nextafter(w, std::numeric_limits<double>::infinity()) - w;
    return double(std::fabs((long double)got - want) / (long double)ulp);
}

TEST(ExpNeg, WithinTwoUlpOfExpOverItsRange) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> wide(0.0, 708.0), narrow(0.0, 4.0);
    double worst = 0;
    for (int i = 0; i < 400000; ++i) {
        const double x = i % 2 ? wide(rng) : narrow(rng);
        worst = std::max(worst, ulps(expNeg(x), std::exp(-(long double)x)));
    }
    // The ends of the reduction's intervals, where r reaches ±ln2/128.
    for (int n = 0; n < 65400; ++n)
        for (const double d : {-1e-12, 0.0, 1e-12}) {
            const double x = (n + 0.5) * (0.69314718055994530942 / 64) + d;
            if (x >= 0 && x < 708) worst = std::max(worst, ulps(expNeg(x), std::exp(-(long double)x)));
        }
    std::printf("expNeg: worst %.2f ulp\n", worst);
    EXPECT_LE(worst, 2.0);
}

TEST(ExpNeg, AbsorbedAndKeptEachAccurateRelativeToThemselves) {
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> exponent(-300.0, 1.5);
    double worstAbsorbed = 0, worstKept = 0;
    for (int i = 0; i < 400000; ++i) {
        const double x = std::pow(10.0, exponent(rng));  // 1e-300 … 30: the thin steps matter most
        const KeptAbsorbed e = keptAndAbsorbed(x);
        worstAbsorbed = std::max(worstAbsorbed, ulps(e.absorbed, -std::expm1(-(long double)x)));
        worstKept = std::max(worstKept, ulps(e.kept, std::exp(-(long double)x)));
    }
    // The interval ends below and around ln2/2, where 1 − e^−x switches its form.
    for (int n = 0; n < 64; ++n)
        for (const double d : {-1e-12, 0.0, 1e-12}) {
            const double x = (n + 0.5) * (0.69314718055994530942 / 64) + d;
            const KeptAbsorbed e = keptAndAbsorbed(x);
            worstAbsorbed = std::max(worstAbsorbed, ulps(e.absorbed, -std::expm1(-(long double)x)));
            worstKept = std::max(worstKept, ulps(e.kept, std::exp(-(long double)x)));
        }
    for (const double x : {std::nextafter(kSeriesEnd, 0.0), kSeriesEnd}) {
        worstAbsorbed = std::max(worstAbsorbed, ulps(keptAndAbsorbed(x).absorbed, -std::expm1(-(long double)x)));
    }
    std::printf("keptAndAbsorbed: worst %.2f ulp (absorbed), %.2f ulp (kept)\n", worstAbsorbed, worstKept);
    EXPECT_LE(worstAbsorbed, 2.0);
    EXPECT_LE(worstKept, 2.0);
}

TEST(ExpNeg, ExactAtZeroAndPastTheRange) {
    EXPECT_EQ(expNeg(0.0), 1.0);
    EXPECT_EQ(keptAndAbsorbed(0.0).kept, 1.0);
    EXPECT_EQ(keptAndAbsorbed(0.0).absorbed, 0.0);
    EXPECT_EQ(expNeg(708.0), 0.0);
    EXPECT_EQ(expNeg(std::numeric_limits<double>::infinity()), 0.0);
    EXPECT_EQ(keptAndAbsorbed(std::numeric_limits<double>::infinity()).absorbed, 1.0);
    EXPECT_TRUE(std::isnan(expNeg(std::numeric_limits<double>::quiet_NaN())));
    EXPECT_GT(expNeg(707.9), 0.0);  // still a normal number below the cut
}

}  // namespace
}  // namespace vdbmarch
