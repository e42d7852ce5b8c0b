// The dense DDA's brick level (DenseField::spans: empty 8³ bricks skipped, full ones
// reported whole, partial ones walked cell by cell) against a brute-force test of every
// cell, on random sparse occupancies and lattices that are not multiples of a brick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "vdbmarch/engine/field/dense/DenseField.h"

namespace vdbmarch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-9;      // in t, rounding of one slab test on rays of length < 1e3
constexpr double kMinChord = 1e-9;  // a chord shorter than this (in voxels) crosses an edge only

struct Volume {
    MediumGeometry g;
    std::array<int, 3> dim{};
    std::vector<float> values;
    float at(int i, int j, int k) const { return values[(std::size_t(i) * dim[1] + j) * dim[2] + k]; }
};

/// Lattice [a − 1, b + 1] with `a` at `lo`; each point is > 0 with probability `p`, plus
/// `blocks` solid blocks of 9–20 points a side (full bricks).
Volume makeVolume(std::array<int, 3> lo, std::array<int, 3> size, double p, int blocks, Interpolation interp,
                  std::uint64_t seed) {
    Volume v;
    v.g.activeLo = lo;
    for (int a = 0; a < 3; ++a) v.g.activeHi[a] = lo[a] + size[a] - 1;
    v.g.setSupport(interp);
    for (int a = 0; a < 3; ++a) v.dim[a] = size[a] + 2;
    v.values.assign(std::size_t(v.dim[0]) * v.dim[1] * v.dim[2], 0.0f);
    std::mt19937_64 rng(seed);
    std::bernoulli_distribution on(p);
    // Only active points (inside [a, b]) may be non-zero, as in a real copy.
    for (int i = 1; i + 1 < v.dim[0]; ++i)
        for (int j = 1; j + 1 < v.dim[1]; ++j)
            for (int k = 1; k + 1 < v.dim[2]; ++k)
                if (on(rng)) v.values[(std::size_t(i) * v.dim[1] + j) * v.dim[2] + k] = 0.5f;
    for (int b = 0; b < blocks; ++b) {
        std::array<int, 3> from{}, to{};
        for (int a = 0; a < 3; ++a) {
            const int side = std::uniform_int_distribution<int>(9, 20)(rng);
            from[a] = std::uniform_int_distribution<int>(1, std::max(1, v.dim[a] - 1 - side))(rng);
            to[a] = std::min(v.dim[a] - 1, from[a] + side);
        }
        for (int i = from[0]; i < to[0]; ++i)
            for (int j = from[1]; j < to[1]; ++j)
                for (int k = from[2]; k < to[2]; ++k) v.values[(std::size_t(i) * v.dim[1] + j) * v.dim[2] + k] = 1.0f;
    }
    return v;
}

/// The chords of the occupied cells, from the values alone (not the product's mask): a
/// trilinear cell [c, c + 1] is occupied when one of its 8 corners is > 0; a nearest cell
/// [i − ½, i + ½] when its voxel is. A ray lying exactly in a face shared with an empty
/// cell sees density 0 there (the face's corners belong to the empty cell), so the
/// traversal may leave it out: required chords are those through the cell's interior
/// (shrunk by 1e-7 voxel), allowed ones those through the closed cell grown by 1e-7.
struct CellChords {
    SpanList required;  // interior chords longer than kMinChord: each must lie inside one span
    SpanList allowed;   // closed chords, merged: each span must lie inside one of them
};
constexpr double kFace = 1e-7;

CellChords bruteForce(const Volume& v, const Ray& r, double t0, double t1) {
    const bool nearest = v.g.interpolation == Interpolation::Nearest;
    const std::array<int, 3> cells{nearest ? v.dim[0] : v.dim[0] - 1, nearest ? v.dim[1] : v.dim[1] - 1,
                                   nearest ? v.dim[2] : v.dim[2] - 1};
    const Vec3 origin(v.g.activeLo[0] - (nearest ? 1.5 : 1.0), v.g.activeLo[1] - (nearest ? 1.5 : 1.0),
                      v.g.activeLo[2] - (nearest ? 1.5 : 1.0));
    const double speed = length(r.d);
    CellChords out;
    for (int i = 0; i < cells[0]; ++i)
        for (int j = 0; j < cells[1]; ++j)
            for (int k = 0; k < cells[2]; ++k) {
                bool occupied = false;
                const int reach = nearest ? 0 : 1;
                for (int di = 0; di <= reach; ++di)
                    for (int dj = 0; dj <= reach; ++dj)
                        for (int dk = 0; dk <= reach; ++dk) occupied = occupied || v.at(i + di, j + dj, k + dk) > 0;
                if (!occupied) continue;
                const Vec3 lo = origin + Vec3(i, j, k);
                double a = t0, b = t1;
                if (!clipToBox(r, lo - Vec3(kFace), lo + Vec3(1.0 + kFace), a, b)) continue;
                out.allowed.push_back({a, b});
                a = t0;
                b = t1;
                if (clipToBox(r, lo + Vec3(kFace), lo + Vec3(1.0 - kFace), a, b) && (b - a) * speed > kMinChord)
                    out.required.push_back({a, b});
            }
    sortAndMerge(out.allowed);
    return out;
}

/// Density along the ray from the values alone (trilinear or nearest), for the check that
/// every t with density > 0 lies in a span.
double densityAt(const Volume& v, const Vec3& p) {
    const double lo[3] = {v.g.activeLo[0] - 1.0, v.g.activeLo[1] - 1.0, v.g.activeLo[2] - 1.0};
    auto value = [&](long i, long j, long k) -> double {
        if (i < 0 || j < 0 || k < 0 || i >= v.dim[0] || j >= v.dim[1] || k >= v.dim[2]) return 0.0;
        return v.at(int(i), int(j), int(k));
    };
    if (v.g.interpolation == Interpolation::Nearest)
        return value(long(std::floor(p.x - lo[0] + 0.5)), long(std::floor(p.y - lo[1] + 0.5)),
                     long(std::floor(p.z - lo[2] + 0.5)));
    const double x = p.x - lo[0], y = p.y - lo[1], z = p.z - lo[2];
    const long i = long(std::floor(x)), j = long(std::floor(y)), k = long(std::floor(z));
    const double fx = x - double(i), fy = y - double(j), fz = z - double(k);
    double d = 0;
    for (int c = 0; c < 8; ++c) {
        const int a = (c >> 2) & 1, b = (c >> 1) & 1, e = c & 1;
        d += (a ? fx : 1 - fx) * (b ? fy : 1 - fy) * (e ? fz : 1 - fz) * value(i + a, j + b, k + e);
    }
    return d;
}

bool within(const Span& s, const SpanList& list) {
    for (const Span& o : list)
        if (o.t0 - kTol <= s.t0 && s.t1 <= o.t1 + kTol) return true;
    return false;
}

void expectSpans(const DenseField& m, const Volume& v, const Ray& r, double t0, double t1, const std::string& what) {
    SpanList got;
    m.spans(r, t0, t1, got);
    for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1].t1, got[i].t0) << what << ": not sorted/merged";
    for (const Span& s : got) ASSERT_LE(s.t0, s.t1) << what;
    // Clip to the cell grid the same way the brute force does (both report within [t0, t1]).
    const CellChords ref = bruteForce(v, r, t0, t1);
    for (const Span& c : ref.required)
        ASSERT_TRUE(within(c, got)) << what << ": occupied cell chord [" << c.t0 << ", " << c.t1 << "] not covered";
    for (const Span& s : got)
        ASSERT_TRUE(within(s, ref.allowed)) << what << ": span [" << s.t0 << ", " << s.t1 << "] outside occupied cells";
    // Independently of cells: wherever the density is > 0 along the ray, a span is reported.
    double a = t0, b = t1;
    if (!clipToBox(r, v.g.boxLo, v.g.boxHi, a, b) || !(b > a)) return;
    for (int n = 0; n < 300; ++n) {
        const double t = a + (b - a) * (n + 0.5) / 300;
        if (!(densityAt(v, r.at(t)) > 0)) continue;
        bool covered = false;
        for (const Span& s : got) covered = covered || (s.t0 - kTol <= t && t <= s.t1 + kTol);
        ASSERT_TRUE(covered) << what << ": density > 0 at t = " << t << " outside every span";
    }
}

struct Occupancy {
    double p;
    int blocks;
};

class DenseBrickSpans : public ::testing::TestWithParam<std::tuple<Interpolation, int>> {};

TEST_P(DenseBrickSpans, RandomObliqueRaysMatchBruteForce) {
    const auto [interp, c] = GetParam();
    const Occupancy cases[] = {{0.0005, 0}, {0.004, 0}, {0.03, 1}, {0.0, 3}, {0.2, 0}, {0.002, 2}};
    const Occupancy occ = cases[c];
    // Sizes that leave clipped bricks at the far faces, and a lattice in negative space.
    const Volume v = makeVolume({-13, 4, -30}, {37, 29, 45}, occ.p, occ.blocks, interp, 77 + std::uint64_t(c));
    const DenseField m(v.g, v.values);
    std::mt19937_64 rng(5 + std::uint64_t(c));
    std::uniform_real_distribution<double> unit(0, 1), dir(-1, 1);
    const Vec3 lo = v.g.boxLo - Vec3(10.0), span = v.g.boxHi - v.g.boxLo + Vec3(20.0);
    for (int n = 0; n < 700; ++n) {
        Ray r{lo + span * Vec3(unit(rng), unit(rng), unit(rng)), {dir(rng), dir(rng), dir(rng)}};
        if (n % 7 == 0) r.d[n % 3] = 0;            // axis-parallel in one axis
        if (n % 11 == 0) r.o = Vec3(std::floor(r.o.x), std::floor(r.o.y), std::floor(r.o.z));  // from a lattice point
        if (length(r.d) < 1e-3) continue;
        const std::string what = "ray " + std::to_string(n);
        expectSpans(m, v, r, 0, kInf, what);
        expectSpans(m, v, r, 2.5, 31.0, what + " segment");
        if (::testing::Test::HasFatalFailure()) return;
    }
}

INSTANTIATE_TEST_SUITE_P(Occupancies, DenseBrickSpans,
                         ::testing::Combine(::testing::Values(Interpolation::Trilinear, Interpolation::Nearest),
                                            ::testing::Range(0, 6)));

TEST(DenseBrickSpans, AxisParallelAndDiagonalRaysOnBrickBorders) {
    // Rays along brick faces and edges (cell coordinates multiples of 8) and through brick
    // corners, where the brick walk and the cell walk meet.
    for (Interpolation interp : {Interpolation::Trilinear, Interpolation::Nearest}) {
        const Volume v = makeVolume({0, 0, 0}, {30, 22, 17}, 0.01, 2, interp, 9);
        const DenseField m(v.g, v.values);
        const Vec3 o = m.cellOrigin();
        for (int a = 0; a <= 24; a += 4)
            for (int b = 0; b <= 16; b += 4)
                for (double off : {0.0, 0.5, 1e-7, -1e-7}) {
                    const double y = o.y + a + off, z = o.z + b + off;
                    expectSpans(m, v, Ray{{o.x - 5, y, z}, {1, 0, 0}}, 0, kInf, "along x");
                    expectSpans(m, v, Ray{{o.x + 40, z, y * 0.5}, {-1, 0, 0}}, 0, kInf, "along -x");
                    expectSpans(m, v, Ray{{o.x + a + off, o.y - 3, z}, {0, 1, 0}}, 0, kInf, "along y");
                    expectSpans(m, v, Ray{{o.x + a + off, o.y + b + off, o.z - 2}, {0, 0, 1}}, 0, kInf, "along z");
                    expectSpans(m, v, Ray{{o.x + off - 8, o.y + a - 8, o.z + b - 8}, {1, 1, 1}}, 0, kInf, "diagonal");
                    expectSpans(m, v, Ray{{o.x + 8 + off, o.y + a, o.z + 0.5}, {0.3, -0.7, 0.9}}, 0, kInf,
                                "inside start");
                    if (::testing::Test::HasFatalFailure()) return;
                }
    }
}

TEST(DenseBrickSpans, FullAndEmptyBricksAgreeWithTheCellWalk) {
    // One full brick region and nothing else: the spans equal the merged walk over occupied
    // cells, computed with the product's own cell walk (no bricks).
    Volume v = makeVolume({0, 0, 0}, {40, 40, 40}, 0.0, 0, Interpolation::Trilinear, 1);
    for (int i = 8; i < 26; ++i)
        for (int j = 8; j < 26; ++j)
            for (int k = 8; k < 26; ++k) v.values[(std::size_t(i) * v.dim[1] + j) * v.dim[2] + k] = 1.0f;
    const DenseField m(v.g, v.values);
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> pos(-10, 52), dir(-1, 1);
    for (int n = 0; n < 2000; ++n) {
        const Ray r{{pos(rng), pos(rng), pos(rng)}, {dir(rng), dir(rng), dir(rng)}};
        if (length(r.d) < 1e-3) continue;
        SpanList walked;
        m.walk(r, 0, kInf, [&](const std::array<int, 3>& c, double ta, double tb) {
            if (m.occupied(c[0], c[1], c[2]) && tb > ta) walked.push_back({ta, tb});
            return true;
        });
        sortAndMerge(walked);
        SpanList got;
        m.spans(r, 0, kInf, got);
        got.erase(std::remove_if(got.begin(), got.end(), [](const Span& s) { return !(s.t1 > s.t0); }), got.end());
        ASSERT_EQ(got.size(), walked.size()) << "ray " << n;
        for (std::size_t i = 0; i < got.size(); ++i) {
            EXPECT_NEAR(got[i].t0, walked[i].t0, kTol) << "ray " << n;
            EXPECT_NEAR(got[i].t1, walked[i].t1, kTol) << "ray " << n;
        }
        expectSpans(m, v, r, 0, kInf, "ray " + std::to_string(n));
        if (::testing::Test::HasFatalFailure()) return;
    }
}

}  // namespace
}  // namespace vdbmarch
