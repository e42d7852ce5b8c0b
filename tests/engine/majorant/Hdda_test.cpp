// The hierarchical DDA against hand-built trees with exact span times, and against a
// brute-force union of every dilated leaf and tile box on random trees.
#include <gtest/gtest.h>

#include <random>

#include "support/DilatedBoxes.h"
#include "vdbmarch/engine/majorant/openvdb/Hdda.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;
using openvdb::FloatTree;
constexpr double kInf = std::numeric_limits<double>::infinity();

using test::Box;
using test::mediumBox;

SpanList hddaSpans(const FloatTree& tree, const Ray& r, double t0 = 0, double t1 = kInf) {
    const Box m = mediumBox(tree);
    SpanList out;
    if (!clipToBox(r, m.lo, m.hi, t0, t1)) return out;
    Hdda(tree).spans(r, t0, t1, out);
    return out;
}

/// The definition: overlap of the ray with M ∩ ∪ [o − 1, o + dim] over leaves with an
/// active voxel and active tiles, merged where they touch.
SpanList bruteForce(const FloatTree& tree, const Ray& r, double t0 = 0, double t1 = kInf) {
    const Box m = mediumBox(tree);
    SpanList out;
    if (!clipToBox(r, m.lo, m.hi, t0, t1)) return out;
    for (const Box& box : test::dilatedBoxes(tree)) {
        double a = t0, b = t1;
        if (clipToBox(r, box.lo, box.hi, a, b) && b > a) out.push_back({a, b});
    }
    sortAndMerge(out);
    return out;
}

void expectSpans(const SpanList& got, const SpanList& want, const std::string& what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (std::size_t i = 0; i < got.size(); ++i) {
        // Exact up to rounding of one slab test (1e-9 in t on rays of length < 1e3).
        EXPECT_NEAR(got[i].t0, want[i].t0, 1e-9) << what << " span " << i;
        EXPECT_NEAR(got[i].t1, want[i].t1, 1e-9) << what << " span " << i;
    }
}

FloatTree twoLeavesWithAGap() {
    FloatTree tree(0.0f);
    // Leaves at x = 0 and x = 16; the leaf at x = 8 exists but has no active voxel.
    tree.setValueOn(Coord(0, 0, 0), 1);
    tree.setValueOn(Coord(7, 7, 7), 1);
    tree.setValueOn(Coord(16, 0, 0), 1);
    tree.setValueOn(Coord(23, 7, 7), 1);
    tree.setValueOff(Coord(10, 3, 3), 5);
    return tree;
}

TEST(Hdda, TwoLeavesWithAnEmptyLeafBetween) {
    const FloatTree tree = twoLeavesWithAGap();
    ASSERT_EQ(tree.leafCount(), 3u);
    // Along +x at y = z = 3.5 from x = -10: dilated boxes x ∈ [-1, 8] and [15, 24].
    const SpanList s = hddaSpans(tree, Ray{{-10, 3.5, 3.5}, {1, 0, 0}});
    expectSpans(s, {{9, 18}, {25, 34}}, "forward");
    // Reversed from x = 30: the same world intervals, t = 30 − x.
    const SpanList r = hddaSpans(tree, Ray{{30, 3.5, 3.5}, {-1, 0, 0}});
    expectSpans(r, {{6, 15}, {22, 31}}, "reversed");
}

TEST(Hdda, AdjacentLeavesMergeIntoOneSpan) {
    FloatTree tree(0.0f);
    for (const Coord& c : {Coord(0, 0, 0), Coord(7, 7, 7), Coord(8, 0, 0), Coord(15, 7, 7)}) tree.setValueOn(c, 1);
    expectSpans(hddaSpans(tree, Ray{{-10, 3.5, 3.5}, {1, 0, 0}}), {{9, 26}}, "merged");
}

TEST(Hdda, ALeafReportsOnlyItsNonZeroVoxelsDilated) {
    FloatTree tree(0.0f);
    tree.setValueOn(Coord(2, 3, 4), 1);  // box [1, 3] x [2, 4] x [3, 5]
    tree.setValueOn(Coord(6, 6, 6), 0);  // active but zero: no density, no span
    expectSpans(hddaSpans(tree, Ray{{-10, 3.5, 4.5}, {1, 0, 0}}), {{11, 13}}, "tight");
    EXPECT_TRUE(hddaSpans(tree, Ray{{-10, 4.5, 4.5}, {1, 0, 0}}).empty());
    EXPECT_TRUE(hddaSpans(tree, Ray{{-10, 6.5, 6.5}, {1, 0, 0}}).empty());
    // A leaf whose active voxels are all zero holds no density at all.
    FloatTree zeros(0.0f);
    zeros.setValueOn(Coord(1, 1, 1), 0);
    zeros.setValueOn(Coord(3, 3, 3), 0);
    EXPECT_TRUE(hddaSpans(zeros, Ray{{-10, 1.5, 1.5}, {1, 0, 0}}).empty());
}

TEST(Hdda, RayPassingNextToALeafInAnotherNode) {
    FloatTree tree(0.0f);
    tree.setValueOn(Coord(0, 0, 0), 1);
    tree.setValueOn(Coord(7, 7, 7), 1);
    // y = -0.5 lies outside the leaf (and outside its internal nodes, which start at 0)
    // but inside the dilated box [-1, 8]: density there is non-zero.
    expectSpans(hddaSpans(tree, Ray{{-10, -0.5, 3.5}, {1, 0, 0}}), {{9, 18}}, "beside");
    // y = -1.5 is outside the dilated box and outside M.
    EXPECT_TRUE(hddaSpans(tree, Ray{{-10, -1.5, 3.5}, {1, 0, 0}}).empty());
}

TEST(Hdda, ActiveTilesAreDilatedToo) {
    FloatTree tree(0.0f);
    tree.addTile(1, Coord(8, 0, 0), 0.5f, true);  // one 8³ tile at the leaf level
    tree.addTile(2, Coord(128, 0, 0), 0.5f, true);  // one 128³ tile
    expectSpans(hddaSpans(tree, Ray{{-10, 3.5, 3.5}, {1, 0, 0}}), {{17, 26}, {137, 266}}, "tiles");
}

TEST(Hdda, EdgeCasesMatchBruteForce) {
    const FloatTree tree = twoLeavesWithAGap();
    const Ray rays[] = {
        {{3.5, 3.5, 3.5}, {1, 0, 0}},         // inside start
        {{30, 3.5, 3.5}, {-1, 0, 0}},         // reversed
        {{3.5, -20, 3.5}, {0, 1, 0}},         // axis-parallel y
        {{-5, -5, -5}, {1, 1, 1}},            // through corners
        {{-1, -1, 20}, {1, 1, 0}},            // misses in z
        {{-3, -3, 3.5}, {1, 1, 0}},           // grazing the box corner
        {{100, 100, 100}, {1, 0, 0}},         // far away, semi-infinite, pointing away
    };
    for (const auto& r : rays) expectSpans(hddaSpans(tree, r), bruteForce(tree, r), "edge case");
}

TEST(Hdda, RandomTreesAndRaysMatchBruteForceAndReversal) {
    std::mt19937_64 rng(7);
    for (int t = 0; t < 20; ++t) {
        FloatTree tree(0.0f);
        std::uniform_int_distribution<int> coord(-150, 150);
        for (int n = 0; n < 40; ++n) tree.setValueOn(Coord(coord(rng), coord(rng) / 2, coord(rng) / 3), 1);
        if (t % 3 == 0) tree.addTile(1, Coord(coord(rng) & ~7, 0, 0), 1.0f, true);
        if (t % 5 == 0) tree.addTile(2, Coord(-256, 128, -128), 1.0f, true);
        std::uniform_real_distribution<double> pos(-200, 200), dir(-1, 1);
        for (int n = 0; n < 200; ++n) {
            Ray r{{pos(rng), pos(rng), pos(rng)}, {dir(rng), dir(rng), dir(rng)}};
            if (n % 4 == 0) r.d[n % 3] = 0;  // axis-parallel in one axis
            if (length(r.d) < 1e-3) continue;
            const SpanList got = hddaSpans(tree, r);
            expectSpans(got, bruteForce(tree, r), "random " + std::to_string(t) + "/" + std::to_string(n));
            // Reversing a finite segment gives the same world-space spans.
            const double len = 600;
            const Ray back{r.at(len), -r.d};
            const SpanList rev = hddaSpans(tree, back, 0, len);
            const SpanList fwd = hddaSpans(tree, r, 0, len);
            ASSERT_EQ(rev.size(), fwd.size());
            for (std::size_t i = 0; i < fwd.size(); ++i) {
                const Span& b = rev[rev.size() - 1 - i];
                EXPECT_NEAR(len - b.t1, fwd[i].t0, 1e-7);
                EXPECT_NEAR(len - b.t0, fwd[i].t1, 1e-7);
            }
        }
    }
}

TEST(Hdda, CoarseSpansCoverTheFineOnes) {
    // Coarse spans (for the exact shadow estimator, which reads every cell of a span) may
    // add empty space inside full leaf-level nodes but must cover every fine span.
    std::mt19937_64 rng(11);
    std::size_t widened = 0;
    for (int t = 0; t < 6; ++t) {
        FloatTree tree(0.0f);
        std::uniform_int_distribution<int> coord(-120, 120);
        for (int n = 0; n < 300; ++n) tree.setValueOn(Coord(coord(rng), coord(rng) / 2, coord(rng) / 3), 1);
        // A node filled by tiles but for 8³ holes, a "full" one: its fine spans have gaps
        // that the coarse ones fill.
        const Coord o(128 * (t % 2), 0, -128 * (t % 3));
        tree.fill(openvdb::CoordBBox(o, o + Coord(127)), 1.0f, true);
        std::uniform_int_distribution<int> block(0, 15);
        for (int n = 0; n < 150; ++n) {
            const Coord b = o + Coord(8 * block(rng), 8 * block(rng), 8 * block(rng));
            tree.fill(openvdb::CoordBBox(b, b + Coord(7)), 0.0f, false);
        }
        const Hdda hdda(tree);
        const Box m = mediumBox(tree);
        std::uniform_real_distribution<double> pos(-250, 250), dir(-1, 1);
        for (int n = 0; n < 300; ++n) {
            Ray r{{pos(rng), pos(rng), pos(rng)}, {dir(rng), dir(rng), dir(rng)}};
            if (n % 4 == 0) r.d[n % 3] = 0;
            if (length(r.d) < 1e-3) continue;
            double t0 = 0, t1 = kInf;
            if (!clipToBox(r, m.lo, m.hi, t0, t1)) continue;
            SpanList fine, coarse;
            hdda.spans(r, t0, t1, fine);
            hdda.spans(r, t0, t1, coarse, true);
            expectSpans(fine, bruteForce(tree, r), "fine " + std::to_string(t) + "/" + std::to_string(n));
            double fineLength = 0, coarseLength = 0;
            for (const Span& f : fine) {
                fineLength += f.t1 - f.t0;
                bool covered = false;
                for (const Span& c : coarse) covered = covered || (c.t0 <= f.t0 && f.t1 <= c.t1);
                EXPECT_TRUE(covered) << "tree " << t << " ray " << n << " span [" << f.t0 << ", " << f.t1 << "]";
            }
            for (const Span& c : coarse) {
                coarseLength += c.t1 - c.t0;
                EXPECT_GE(c.t0, t0);
                EXPECT_LE(c.t1, t1);
            }
            if (coarseLength > fineLength + 1e-6) ++widened;
        }
    }
    EXPECT_GT(widened, 20u);  // coarse spans do skip the leaf walk somewhere
}

}  // namespace
}  // namespace vdbmarch
