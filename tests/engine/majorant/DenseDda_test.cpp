// The dense Amanatides–Woo DDA against a brute-force slab test of every cell.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "vdbmarch/engine/field/dense/DenseField.h"

namespace vdbmarch {
namespace {

struct Visit {
    std::array<int, 3> cell;
    double ta, tb;
};

// A cell counts when the ray's chord through it is longer than 1e-9 voxel (issue #2).
constexpr double kMinChord = 1e-9;

DenseField makeGrid(Interpolation interp) {
    MediumGeometry g;
    g.activeLo = {0, 0, 0};
    g.activeHi = {9, 6, 4};
    g.setSupport(interp);
    const std::size_t n = std::size_t(12) * 9 * 7;
    return DenseField(g, std::vector<float>(n, 1.0f));
}

std::vector<Visit> ddaVisits(const DenseField& m, const Ray& r, double t0, double t1) {
    std::vector<Visit> out;
    const double speed = length(r.d);
    m.walk(r, t0, t1, [&](const std::array<int, 3>& c, double ta, double tb) {
        if ((tb - ta) * speed > kMinChord) out.push_back({c, ta, tb});
        return true;
    });
    return out;
}

std::vector<Visit> bruteForce(const DenseField& m, const Ray& r, double t0, double t1) {
    std::vector<Visit> out;
    const double speed = length(r.d);
    const auto& dims = m.cellDims();
    for (int i = 0; i < dims[0]; ++i)
        for (int j = 0; j < dims[1]; ++j)
            for (int k = 0; k < dims[2]; ++k) {
                const Vec3 lo = m.cellOrigin() + Vec3(i, j, k);
                double a = t0, b = t1;
                if (clipToBox(r, lo, lo + Vec3(1.0), a, b) && (b - a) * speed > kMinChord)
                    out.push_back({{i, j, k}, a, b});
            }
    std::sort(out.begin(), out.end(), [](const Visit& x, const Visit& y) { return x.ta < y.ta; });
    return out;
}

void expectSameCells(const DenseField& m, const Ray& r, double t0, double t1, const std::string& what) {
    const auto dda = ddaVisits(m, r, t0, t1);
    const auto ref = bruteForce(m, r, t0, t1);
    ASSERT_EQ(dda.size(), ref.size()) << what;
    for (std::size_t n = 0; n < dda.size(); ++n) {
        ASSERT_EQ(dda[n].cell, ref[n].cell) << what << " visit " << n;
        // Entry/exit times agree to rounding (1e-9 in t over rays of length ~30).
        EXPECT_NEAR(dda[n].ta, ref[n].ta, 1e-9) << what;
        EXPECT_NEAR(dda[n].tb, ref[n].tb, 1e-9) << what;
    }
}

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(DenseDda, RandomRaysMatchBruteForce) {
    for (Interpolation interp : {Interpolation::Trilinear, Interpolation::Nearest}) {
        const DenseField m = makeGrid(interp);
        std::mt19937_64 rng(42);
        std::uniform_real_distribution<double> pos(-6, 16), dir(-1, 1);
        for (int n = 0; n < 3000; ++n) {
            Ray r{{pos(rng), pos(rng) * 0.7, pos(rng) * 0.5}, {dir(rng), dir(rng), dir(rng)}};
            if (length(r.d) < 1e-3) continue;
            // Semi-infinite rays (t ≥ 0, OpenVDB #1710), and finite segments.
            expectSameCells(m, r, 0, kInf, "semi-infinite ray " + std::to_string(n));
            expectSameCells(m, r, 0.5, 7.5, "segment " + std::to_string(n));
        }
    }
}

TEST(DenseDda, EdgeCases) {
    const DenseField m = makeGrid(Interpolation::Trilinear);  // cells [-1, 10] x [-1, 7] x [-1, 5]
    struct Case {
        const char* name;
        Ray ray;
    };
    const Case cases[] = {
        {"inside start", {{3.3, 2.2, 1.1}, {0.3, -0.5, 0.8}}},
        {"reversed", {{20.0, 3.3, 2.1}, {-1.0, 0.01, -0.02}}},
        {"axis-parallel x", {{-5.0, 2.5, 1.5}, {1, 0, 0}}},
        {"axis-parallel -y", {{4.25, 30.0, 0.75}, {0, -2, 0}}},
        {"axis-parallel z inside", {{0.5, 0.5, 0.5}, {0, 0, 1}}},
        {"through lattice corners", {{-3.0, -3.0, -3.0}, {1, 1, 1}}},
        {"grazing a box corner", {{-2.0, -2.0, 0.3}, {1, 1, 0}}},
        {"start on a face", {{-1.0, 2.5, 2.5}, {1, 0.2, 0.1}}},
        {"missing", {{-5.0, 20.0, 0}, {1, 0, 0}}},
        {"pointing away", {{-5.0, 2.0, 2.0}, {-1, 0, 0}}},
    };
    for (const auto& c : cases) expectSameCells(m, c.ray, 0, kInf, c.name);
    // A ray that misses reports nothing at all.
    EXPECT_TRUE(ddaVisits(m, cases[8].ray, 0, kInf).empty());
    EXPECT_TRUE(ddaVisits(m, cases[9].ray, 0, kInf).empty());
    // The diagonal through lattice corners crosses only the diagonal cells (c, c, c),
    // c = -1..4 (z ends at 5): no zero-length side cells.
    EXPECT_EQ(ddaVisits(m, cases[5].ray, 0, kInf).size(), 6u);
}

TEST(DenseDda, SpansCoverExactlyTheOccupiedCells) {
    MediumGeometry g;
    g.activeLo = {0, 0, 0};
    g.activeHi = {9, 0, 0};
    g.setSupport(Interpolation::Trilinear);
    // Lattice x = -1..10 at y, z = -1..1; non-zero points at x = 1 and x = 7 (y = z = 0).
    std::vector<float> v(12 * 3 * 3, 0.0f);
    auto at = [&](int x, int y, int z) -> float& { return v[(std::size_t(x + 1) * 3 + (y + 1)) * 3 + (z + 1)]; };
    at(1, 0, 0) = 1;
    at(7, 0, 0) = 1;
    const DenseField m(g, v);
    SpanList spans;
    const Ray r{{-5, 0.25, 0.25}, {1, 0, 0}};
    m.spans(r, 0, kInf, spans);
    // Trilinear support of a point at x = 1 is cells [0, 1] and [1, 2]: x ∈ [0, 2], t = x + 5.
    ASSERT_EQ(spans.size(), 2u);
    EXPECT_DOUBLE_EQ(spans[0].t0, 5.0);
    EXPECT_DOUBLE_EQ(spans[0].t1, 7.0);
    EXPECT_DOUBLE_EQ(spans[1].t0, 11.0);
    EXPECT_DOUBLE_EQ(spans[1].t1, 13.0);
}

}  // namespace
}  // namespace vdbmarch
