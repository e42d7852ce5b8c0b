// The merge of a pixel's strata into one deep list (engine/film/DeepPixel), checked with
// the test's own front-to-back flattening (C = Σ C_i Π_{j<i}(1 − A_j), as OpenEXR's
// "Interpreting Deep Pixels" defines it) against the strata's mean light and
// transmittance, which are computed here from the segments alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "vdbmarch/engine/film/DeepPixel.h"
#include "vdbmarch/engine/film/Layers.h"

namespace vdbmarch {
namespace {

struct Flattened {
    Rgb C{0.0};
    double A = 0;
};

Flattened flatten(const std::vector<DeepSample>& samples) {
    Flattened f;
    double keep = 1;
    for (const DeepSample& s : samples) {
        f.C += Rgb(s.r, s.g, s.b) * keep;
        keep *= 1 - double(s.a);
    }
    f.A = 1 - keep;
    return f;
}

/// A ray's segments through a grey medium of random density: `runs` runs of consecutive
/// steps (gaps between), each step of length h with optical depth τ_k and light dL_k.
std::vector<DeepSegment> randomRay(std::mt19937& rng, double start, int runs, double maxOpacity, Rgb& L, Rgb& T) {
    std::uniform_real_distribution<double> U(0, 1);
    DeepSegmenter seg;
    const double h = 0.01, u = U(rng);
    seg.begin(start, h, u, maxOpacity);
    double Tn[3] = {1, 1, 1}, Ln[3] = {0, 0, 0};
    std::int64_t k = 0;
    for (int r = 0; r < runs; ++r) {
        k += 3 + std::int64_t(U(rng) * 20);  // a gap
        const int steps = 5 + int(U(rng) * 60);
        for (int s = 0; s < steps; ++s, ++k) {
            const double tau = 0.03 * U(rng), kept = std::exp(-tau);
            double before[3] = {Tn[0], Tn[1], Tn[2]}, dL[3];
            for (int c = 0; c < 3; ++c) {
                dL[c] = Tn[c] * (1 - kept) * (0.2 + 0.1 * c);
                Ln[c] += dL[c];
                Tn[c] *= kept;
            }
            seg.add(k, before, Tn, dL);
        }
    }
    L = Rgb(Ln[0], Ln[1], Ln[2]);
    T = Rgb(Tn[0], Tn[1], Tn[2]);
    return seg.segments();
}

TEST(DeepPixel, FlatteningGivesTheStrataMeansWhateverTheyOverlap) {
    std::mt19937 rng(7);
    for (int strata : {1, 2, 4, 9}) {
        for (const double delta : {0.02, 0.1}) {
            DeepPixel pixel;
            pixel.begin(delta);
            Rgb meanL(0.0), meanT(0.0);
            for (int s = 0; s < strata; ++s) {
                Rgb L, T;
                pixel.addStratum(randomRay(rng, 3.0 + 0.013 * s, 4, delta, L, T));
                meanL += L / double(strata);
                meanT += T / double(strata);
            }
            std::vector<DeepSample> out;
            const std::uint32_t n = pixel.finish(Rgb(0.0), out);
            ASSERT_EQ(n, out.size());
            const Flattened f = flatten(out);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.C[c], meanL[c], 1e-6 * meanL[c]) << strata << " strata";
            EXPECT_NEAR(f.A, 1 - meanT[0], 1e-6);
            // Front to back, non-overlapping, each within the deep opacity unless one step
            // alone exceeds it (a step here is at most 1 − e^−0.03).
            for (std::size_t i = 0; i < out.size(); ++i) {
                EXPECT_LT(out[i].z, out[i].zBack);
                if (i > 0) {
                    EXPECT_LE(out[i - 1].zBack, out[i].z);
                }
                EXPECT_LE(out[i].a, std::max(delta, 1 - std::exp(-0.03)) + 1e-6);
            }
            std::printf("%d strata, deep opacity %.2f: %u samples\n", strata, delta, n);
        }
    }
}

TEST(DeepPixel, TheBackgroundIsAnOpaqueSampleAtTheLargestFloat) {
    std::mt19937 rng(3);
    DeepPixel pixel;
    pixel.begin(0.02);
    Rgb L, T;
    pixel.addStratum(randomRay(rng, 1.0, 2, 0.02, L, T));
    const Rgb bg(0.3, 0.2, 0.1);
    std::vector<DeepSample> out;
    pixel.finish(T * bg, out);
    ASSERT_FALSE(out.empty());
    EXPECT_EQ(out.back().z, kEmptyZ);
    EXPECT_EQ(out.back().a, 1.0f);
    const Flattened f = flatten(out);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.C[c], L[c] + T[c] * bg[c], 1e-6);
    EXPECT_NEAR(f.A, 1.0, 1e-12);
}

// A strongly chromatic σ drives A = 1 − mean_rgb(ratio) to 1 while red still passes: the
// product Π(1 − A) in front falls below what a float divides by (10⁻³⁰) long before red's
// transmittance does. Later light and the background then join the last sample, so that
// flattening still gives L + T·background.
TEST(DeepPixel, AChromaticMediumKeepsItsBackgroundWhenMeanOpacityReachesOne) {
    DeepSegmenter seg;
    seg.begin(0.0, 0.01, 0.5, 0.02);
    const double kept[3] = {0.99, 0.6, 0.05};
    double T[3] = {1, 1, 1}, L[3] = {0, 0, 0};
    for (std::int64_t k = 0; k < 200; ++k) {
        const double before[3] = {T[0], T[1], T[2]};
        double dL[3];
        for (int c = 0; c < 3; ++c) {
            dL[c] = 0.3 * T[c] * (1 - kept[c]);
            L[c] += dL[c];
            T[c] *= kept[c];
        }
        seg.add(k, before, T, dL);
    }
    DeepPixel pixel;
    pixel.begin(0.02);
    pixel.addStratum(seg.segments());
    const Rgb bg(0.5, 0.4, 0.3);
    std::vector<DeepSample> out;
    pixel.finish(Rgb(T[0], T[1], T[2]) * bg, out);
    const Flattened f = flatten(out);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.C[c], L[c] + T[c] * bg[c], 1e-5 * (L[c] + T[c] * bg[c])) << c;
    for (const DeepSample& s : out) {
        EXPECT_TRUE(std::isfinite(s.r) && std::isfinite(s.g) && std::isfinite(s.b));
    }
    EXPECT_GT(T[0], 0.1);  // red still passes behind the medium
}

TEST(DeepPixel, PastTheCapNeighboursMergeAndFlatteningHolds) {
    // Many thin runs split by gaps: more samples than kMaxDeepSamples.
    std::mt19937 rng(11);
    DeepSegmenter seg;
    seg.begin(0.0, 0.01, 0.5, 0.02);
    double T[3] = {1, 1, 1}, Ltot[3] = {0, 0, 0};
    for (std::int64_t k = 0; k < 4 * std::int64_t(kMaxDeepSamples); k += 2) {  // every other step: gaps
        const double before[3] = {T[0], T[1], T[2]}, kept = 0.9995;
        double dL[3];
        for (int c = 0; c < 3; ++c) {
            dL[c] = T[c] * (1 - kept);
            Ltot[c] += dL[c];
            T[c] *= kept;
        }
        seg.add(k, before, T, dL);
    }
    ASSERT_GT(seg.segments().size(), kMaxDeepSamples);
    DeepPixel pixel;
    pixel.begin(0.02);
    pixel.addStratum(seg.segments());
    std::vector<DeepSample> out;
    const std::uint32_t n = pixel.finish(Rgb(0.0), out);
    EXPECT_LE(n, kMaxDeepSamples);
    const Flattened f = flatten(out);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.C[c], Ltot[c], 1e-5 * Ltot[c]);
    EXPECT_NEAR(f.A, 1 - T[0], 1e-5);
}

}  // namespace
}  // namespace vdbmarch
