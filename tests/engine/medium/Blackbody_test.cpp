/// @file Blackbody_test.cpp
/// The blackbody colour of model.md §8 against a computation written here from first
/// principles: Planck's law from h, c and k_B, integrated by Simpson's rule over the CIE's
/// full 1 nm table (the engine sums the 5 nm one), and the XYZ → Rec.709 matrix derived
/// from the primaries' and D65's chromaticities (the engine has IEC 61966-2-1's numbers).
/// And the table's data against a published colour: CIE illuminant A, a Planckian
/// radiator at 2848 K under the old c2 = 1.435e-2 m·K (2856 K today), has x, y =
/// 0.44757, 0.40745 (CIE 015).
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "support/ReferenceBlackbody.h"
#include "vdbmarch/engine/medium/Blackbody.h"

namespace vdbmarch {
namespace {

using test::Mat3;
using test::cie1nm;
using test::planckXyz;
using test::reference;
using test::rgbToXyz;

TEST(Blackbody, MatchesAnIndependentIntegrationWithinTwoTenthsOfAPercentPerChannel) {
    ASSERT_EQ(cie1nm().size(), 471u);
    double worst = 0;
    for (double k : {1000.0, 1500.0, 2000.0, 3000.0, 4000.0, 5500.0, 6500.0, 8000.0, 10000.0, 12000.0}) {
        const Rgb ours = blackbodyColor(k, BlackbodyMode::Normalized), ref = reference(k);
        for (int c = 0; c < 3; ++c) {
            if (ref[c] == 0) {
                // Clamped: a negative Rec.709 component (blue below ~1900 K).
                EXPECT_EQ(ours[c], 0.0) << k << " K channel " << c;
                continue;
            }
            const double rel = std::abs(ours[c] / ref[c] - 1);
            worst = std::max(worst, rel);
            EXPECT_LT(rel, 2e-3) << k << " K channel " << c << ": " << ours[c] << " vs " << ref[c];
        }
    }
    RecordProperty("worst_relative_error", std::to_string(worst));
    std::printf("blackbody: worst per-channel relative error vs the 1 nm integration %.2e\n", worst);
}

TEST(Blackbody, TheTableReproducesIlluminantA) {
    // Illuminant A: Planck at 2848 K with c2 = 1.435e-2 m K, i.e. at 2848 * c2 / 1.435e-2
    // under today's c2; its published chromaticity is (0.44757, 0.40745).
    const double c2 = 1.438776877e-2, kelvin = 2848 * c2 / 1.435e-2;
    const Rgb rgb = blackbodyColor(kelvin, BlackbodyMode::Normalized);
    ASSERT_GT(minComponent(rgb), 0) << "no channel may be clamped here";
    const Mat3 m = rgbToXyz();
    long double xyz[3];
    for (int r = 0; r < 3; ++r) xyz[r] = m[r][0] * rgb.x + m[r][1] * rgb.y + m[r][2] * rgb.z;
    const long double sum = xyz[0] + xyz[1] + xyz[2];
    EXPECT_NEAR(double(xyz[0] / sum), 0.44757, 2e-4);
    EXPECT_NEAR(double(xyz[1] / sum), 0.40745, 2e-4);
    // Luminance 1, up to the difference between the engine's published matrix (7 digits)
    // and the one derived here.
    EXPECT_NEAR(double(xyz[1]), 1.0, 1e-4) << "luminance 1 (normalized)";
    // The same through the test's own integration, as a check of the check.
    const std::array<long double, 3> ref = planckXyz(2848, 1.435e-2);
    const long double s = ref[0] + ref[1] + ref[2];
    EXPECT_NEAR(double(ref[0] / s), 0.44757, 1e-4);
    EXPECT_NEAR(double(ref[1] / s), 0.40745, 1e-4);
}

TEST(Blackbody, LuminanceIsOneAndPhysicalScalesByTheFourthPower) {
    const double lum[3] = {0.2126, 0.7152, 0.0722};  // Rec.709's Y row
    for (double k : {2500.0, 4000.0, 6500.0, 20000.0}) {
        const Rgb n = blackbodyColor(k, BlackbodyMode::Normalized), p = blackbodyColor(k, BlackbodyMode::Physical);
        EXPECT_NEAR(lum[0] * n.x + lum[1] * n.y + lum[2] * n.z, 1.0, 2e-4) << k;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], n[c] * std::pow(k / 1000, 4), 1e-12 * p[c]) << k;
    }
    EXPECT_EQ(blackbodyColor(1000, BlackbodyMode::Physical), blackbodyColor(1000, BlackbodyMode::Normalized));
    EXPECT_EQ(blackbodyColor(0, BlackbodyMode::Normalized), Rgb(0.0));
    EXPECT_EQ(blackbodyColor(-300, BlackbodyMode::Physical), Rgb(0.0));
    EXPECT_EQ(blackbodyColor(std::nan(""), BlackbodyMode::Normalized), Rgb(0.0));
    // Hotter is bluer: the red / blue ratio falls with temperature.
    EXPECT_GT(blackbodyColor(3000, BlackbodyMode::Normalized).x / blackbodyColor(3000, BlackbodyMode::Normalized).z,
              blackbodyColor(9000, BlackbodyMode::Normalized).x / blackbodyColor(9000, BlackbodyMode::Normalized).z);
    // A few kelvin neither overflows nor gives NaN: a deep red.
    const Rgb cold = blackbodyColor(3, BlackbodyMode::Normalized);
    EXPECT_TRUE(std::isfinite(cold.x) && cold.x > 1 && cold.z == 0) << cold.x << " " << cold.z;
}

TEST(Blackbody, TheRenderTableFollowsTheComputedColour) {
    for (BlackbodyMode mode : {BlackbodyMode::Normalized, BlackbodyMode::Physical}) {
        const BlackbodyTable table(mode);
        double worst = 0;
        for (double k = 0.5; k < 2e5; k *= 1.0137) {
            const Rgb a = table(k), b = blackbodyColor(k, mode);
            const double scale = std::max(maxComponent(b), 1e-300);
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[c] - b[c]) / scale);
        }
        EXPECT_LT(worst, 2e-5) << toString(mode);
        EXPECT_EQ(table(0), Rgb(0.0));
        EXPECT_EQ(table(-5), Rgb(0.0));
    }
}

}  // namespace
}  // namespace vdbmarch
