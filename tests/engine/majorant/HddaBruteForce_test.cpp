// The hierarchical DDA's walk path (leaf-level nodes with more than 24 occupied slots,
// walked slot by slot with the one-voxel neighbour rule) against brute force: the union
// of every dilated leaf and tile box [o − 1, o + dim] (model.md §6), on trees with many
// leaves per node, leaves at node borders, empty leaves and active tiles, under thousands
// of random oblique rays and hand-picked axis-parallel, grazing and inside-start rays.
// The sparse medium's other traversal, the brick map's fine spans (each brick's box of
// cells), is held to the same coverage on the same trees and rays, and to staying inside
// the occupied bricks.
#include <gtest/gtest.h>

#include <random>

#include <openvdb/tools/Interpolation.h>

#include "support/DilatedBoxes.h"
#include "vdbmarch/engine/field/openvdb/BrickCover.h"
#include "vdbmarch/engine/majorant/BrickMap.h"
#include "vdbmarch/engine/majorant/openvdb/Hdda.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;
using openvdb::FloatTree;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Span times agree to rounding of one slab test: 1e-9 in t on rays of length < 1e4.
constexpr double kTol = 1e-9;

using test::Box;
using test::dilatedBoxes;
using test::mediumBox;

/// The merged chords of `boxes`, each grown by `grow` voxels (negative: shrunk), within [t0, t1].
SpanList chords(const std::vector<Box>& boxes, const Ray& r, double t0, double t1, double grow) {
    SpanList out;
    for (const Box& b : boxes) {
        double a = t0, c = t1;
        if (clipToBox(r, b.lo - Vec3(grow), b.hi + Vec3(grow), a, c) && c > a) out.push_back({a, c});
    }
    sortAndMerge(out);
    return out;
}

bool within(const Span& s, const SpanList& list, double tol) {
    for (const Span& o : list)
        if (o.t0 - tol <= s.t0 && s.t1 <= o.t1 + tol) return true;
    return false;
}

/// A traversal that reports what it must and no more: it covers every chord through a
/// box's interior (shrunk by 1e-6 voxel), and stays inside the chords of the closed boxes
/// (grown by 1e-6). On a box's face the density is 0, so a ray lying exactly in a face may
/// or may not report it; everywhere else this is exact equality with brute force.
enum class Under { Hdda, BrickMap };

struct Checked {
    const FloatTree& tree;
    Under under = Under::Hdda;
    std::vector<Box> boxes = dilatedBoxes(tree);
    Box m = mediumBox(tree);
    Hdda hdda{tree};
    std::vector<BrickMap::Occupied> covered = coveredBricks(tree);
    BrickMap map{covered};
    openvdb::tree::ValueAccessor<const FloatTree> acc{tree};

    /// Spans of the traversal under test over the ray's overlap [t0, t1] with M; false
    /// when it misses M.
    bool spans(const Ray& r, double& t0, double& t1, SpanList& out) const {
        out.clear();
        if (!clipToBox(r, m.lo, m.hi, t0, t1)) return false;
        if (under == Under::Hdda) {
            hdda.spans(r, t0, t1, out);
        } else {
            map.fineSpans(r, t0, t1, out);
        }
        return true;
    }

    /// What a span may not leave: the closed dilated boxes (HDDA), or each occupied
    /// brick's box of cells widened by the brick map's margin (per-brick unions of the
    /// leaves' pieces), which lie inside the occupied bricks.
    SpanList outerChords(const Ray& r, double t0, double t1) const {
        if (under == Under::Hdda) return chords(boxes, r, t0, t1, 1e-6);
        std::vector<Box> cells;
        for (const BrickMap::Occupied& b : covered) {
            const Vec3 o(b.origin[0], b.origin[1], b.origin[2]);
            cells.push_back({o + Vec3(b.lo[0], b.lo[1], b.lo[2]), o + Vec3(b.hi[0] + 1.0, b.hi[1] + 1.0, b.hi[2] + 1.0)});
        }
        return chords(cells, r, t0, t1, BrickMap::kBoxMargin + 1e-6);
    }

    void expectSandwiched(const Ray& r, const std::string& what) {
        double t0 = 0, t1 = kInf;
        SpanList got;
        if (!spans(r, t0, t1, got)) return;  // misses M: brute force has nothing either
        for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1].t1, got[i].t0) << what << ": not merged";
        for (const Span& s : chords(boxes, r, t0, t1, -1e-6))
            ASSERT_TRUE(within(s, got, kTol)) << what << ": box interior [" << s.t0 << ", " << s.t1 << "] not covered";
        const SpanList outer = outerChords(r, t0, t1);
        for (const Span& s : got)
            ASSERT_TRUE(within(s, outer, kTol)) << what << ": span [" << s.t0 << ", " << s.t1 << "] outside every box";
        expectDensityCovered(r, t0, t1, got, what);
    }

    /// Exact equality with brute force over the closed boxes, for rays in general position
    /// (the HDDA; the brick map's boxes are looser by design).
    void expectExact(const Ray& r, const std::string& what) {
        if (under != Under::Hdda) return;
        double t0 = 0, t1 = kInf;
        SpanList got;
        const SpanList want = spans(r, t0, t1, got) ? chords(boxes, r, t0, t1, 0.0) : SpanList{};
        ASSERT_EQ(got.size(), want.size()) << what;
        for (std::size_t i = 0; i < got.size(); ++i) {
            EXPECT_NEAR(got[i].t0, want[i].t0, kTol) << what << " span " << i;
            EXPECT_NEAR(got[i].t1, want[i].t1, kTol) << what << " span " << i;
        }
    }

    /// Independently of the boxes: wherever OpenVDB's own trilinear sampler reads a
    /// density > 0 along the ray, some span must be reported.
    void expectDensityCovered(const Ray& r, double t0, double t1, const SpanList& got, const std::string& what) {
        if (!(t1 > t0)) return;
        constexpr int kSamples = 400;
        for (int n = 0; n < kSamples; ++n) {
            const double t = t0 + (t1 - t0) * (n + 0.5) / kSamples;
            const Vec3 p = r.at(t);
            const float d = openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(p.x, p.y, p.z));
            if (!(d > 0)) continue;
            bool covered = false;
            for (const Span& s : got) covered = covered || (s.t0 - kTol <= t && t <= s.t1 + kTol);
            ASSERT_TRUE(covered) << what << ": density " << d << " at t = " << t << " outside every span";
        }
    }
};

/// Leaf-level nodes (128³) of `tree` and their occupied slots (children + active tiles).
std::vector<std::size_t> occupiedSlotsPerNode2(const FloatTree& tree) {
    std::vector<std::size_t> out;
    for (auto n1 = tree.root().cbeginChildOn(); n1; ++n1)
        for (auto n2 = n1->cbeginChildOn(); n2; ++n2) {
            std::size_t count = 0;
            for (auto leaf = n2->cbeginChildOn(); leaf; ++leaf) count += !leaf->isEmpty();
            for (auto tile = n2->cbeginValueOn(); tile; ++tile) ++count;
            out.push_back(count);
        }
    return out;
}

/// A leaf at slot `s` of the 128³ node at `node` with a few active voxels, some of them on
/// the leaf's faces (the box does not depend on which voxels are active, the density does).
Coord slotOrigin(const Coord& node, const Coord& s) { return node + Coord(s.x() * 8, s.y() * 8, s.z() * 8); }

void addLeaf(FloatTree& tree, const Coord& node, const Coord& s, std::mt19937_64& rng) {
    const Coord o = slotOrigin(node, s);
    std::uniform_int_distribution<int> v(0, 7), n(1, 4);
    for (int i = n(rng); i > 0; --i) tree.setValueOn(o + Coord(v(rng), v(rng), v(rng)), 0.5f);
    if (n(rng) == 1) tree.setValueOn(o + Coord(7, v(rng), 0), 1.0f);
}

enum class Pattern { Sparse, Dense, Borders };

FloatTree makeTree(Pattern p, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    FloatTree tree(0.0f);
    std::uniform_int_distribution<int> slot(0, 15);
    std::bernoulli_distribution coin(0.5);
    switch (p) {
        case Pattern::Sparse: {
            // 40–200 random leaves in one node, a few empty leaves and 8³ tiles among them,
            // plus a second node in negative space.
            for (const Coord node : {Coord(0, 0, 0), Coord(-128, -128, 0)}) {
                const int leaves = std::uniform_int_distribution<int>(40, 200)(rng);
                for (int i = 0; i < leaves; ++i) addLeaf(tree, node, Coord(slot(rng), slot(rng), slot(rng)), rng);
                for (int i = 0; i < 5; ++i) {
                    const Coord s(slot(rng), slot(rng), slot(rng));
                    if (!tree.probeConstLeaf(slotOrigin(node, s))) tree.setValueOff(slotOrigin(node, s) + Coord(3), 0.0f);
                }
                for (int i = 0; i < 4; ++i) {
                    const Coord s(slot(rng), slot(rng), slot(rng));
                    if (!tree.probeConstLeaf(slotOrigin(node, s))) tree.addTile(1, slotOrigin(node, s), 0.25f, true);
                }
            }
            break;
        }
        case Pattern::Dense: {
            // About half of all 16³ slots of one node: the walk meets a leaf at nearly every step.
            const Coord node(128, 0, -128);
            for (int x = 0; x < 16; ++x)
                for (int y = 0; y < 16; ++y)
                    for (int z = 0; z < 16; ++z)
                        if (coin(rng)) addLeaf(tree, node, Coord(x, y, z), rng);
            break;
        }
        case Pattern::Borders: {
            // Leaves on the outer slots of two neighbouring 128³ nodes across x = 128, and of
            // nodes on both sides of the 4096³ node border at y = 4096, so the dilation of
            // one node's leaves reaches into its neighbour and into another internal node.
            for (const Coord node : {Coord(0, 3968, 0), Coord(128, 3968, 0), Coord(0, 4096, 0), Coord(128, 4096, 0)}) {
                for (int a = 0; a < 16; ++a)
                    for (int b = 0; b < 16; b += 3) {
                        addLeaf(tree, node, Coord(0, a, b), rng);
                        addLeaf(tree, node, Coord(15, b, a), rng);
                        addLeaf(tree, node, Coord(a, 0, b), rng);
                        addLeaf(tree, node, Coord(b, 15, a), rng);
                    }
                tree.addTile(1, node + Coord(64, 64, 64), 0.5f, true);
            }
            tree.addTile(2, Coord(256, 3968, 0), 0.5f, true);  // an active 128³ tile beside them
            break;
        }
    }
    return tree;
}

class HddaWalkPath : public ::testing::TestWithParam<std::tuple<Pattern, int, Under>> {};

TEST_P(HddaWalkPath, RandomRaysMatchBruteForce) {
    const auto [pattern, seed, under] = GetParam();
    const FloatTree tree = makeTree(pattern, std::uint64_t(seed));
    // The walk path, not the direct box tests, must be under test.
    std::size_t walked = 0;
    for (std::size_t n : occupiedSlotsPerNode2(tree)) walked += n > 24;
    ASSERT_GE(walked, 1u);
    Checked check{tree, under};
    ASSERT_FALSE(check.map.empty());
    const Box& m = check.m;
    std::mt19937_64 rng(1000 + std::uint64_t(seed));
    std::uniform_real_distribution<double> unit(0, 1), dir(-1, 1);
    auto inM = [&](double slack) {
        return Vec3(m.lo.x - slack + unit(rng) * (m.hi.x - m.lo.x + 2 * slack),
                    m.lo.y - slack + unit(rng) * (m.hi.y - m.lo.y + 2 * slack),
                    m.lo.z - slack + unit(rng) * (m.hi.z - m.lo.z + 2 * slack));
    };
    for (int n = 0; n < 1500; ++n) {
        const std::string what = "ray " + std::to_string(n);
        // Oblique rays from outside and inside M, and rays aimed at a random box.
        Ray r{inM(n % 3 == 0 ? 0.0 : 60.0), {dir(rng), dir(rng), dir(rng)}};
        if (n % 5 == 1) {
            const Box& b = check.boxes[std::size_t(unit(rng) * double(check.boxes.size())) % check.boxes.size()];
            const Vec3 target = b.lo + (b.hi - b.lo) * Vec3(unit(rng), unit(rng), unit(rng));
            r.d = target - r.o;
        }
        if (length(r.d) < 1e-3) continue;
        check.expectExact(r, what);
        check.expectSandwiched(r, what);
        if (::testing::Test::HasFatalFailure()) return;
    }
}

INSTANTIATE_TEST_SUITE_P(Trees, HddaWalkPath,
                         ::testing::Combine(::testing::Values(Pattern::Sparse, Pattern::Dense, Pattern::Borders),
                                            ::testing::Values(1, 2, 3), ::testing::Values(Under::Hdda, Under::BrickMap)));

TEST(HddaWalkPath, AxisParallelAndGrazingRaysBesideLeaves) {
    // Rays parallel to the axes at every offset around a leaf's faces: inside the dilation
    // (o − 1 < y < o + 8), exactly on its faces, and just outside, in walked nodes. Under
    // the sanitizers (which check memory, not geometry, and run it 6× slower) 6 leaves of
    // each tree instead of 20: the same code paths, a third of the rays.
#if defined(__SANITIZE_ADDRESS__)
    constexpr int kLeaves = 6;
#else
    constexpr int kLeaves = 20;
#endif
    for (const auto& [p, under] : {std::pair{Pattern::Sparse, Under::Hdda}, std::pair{Pattern::Dense, Under::Hdda},
                                   std::pair{Pattern::Borders, Under::Hdda}, std::pair{Pattern::Sparse, Under::BrickMap},
                                   std::pair{Pattern::Dense, Under::BrickMap}, std::pair{Pattern::Borders, Under::BrickMap}}) {
        const FloatTree tree = makeTree(p, 11);
        Checked check{tree, under};
        const std::vector<double> offsets{-1.5, -1.0 - 1e-7, -1.0, -1.0 + 1e-7, -0.5, 0.0, 3.5,
                                          7.0, 8.0 - 1e-7, 8.0, 8.0 + 1e-7, 8.5, 9.0};
        int count = 0;
        for (auto leaf = tree.cbeginLeaf(); leaf && count < kLeaves; ++leaf) {
            if (leaf->isEmpty()) continue;
            ++count;
            const Coord o = leaf->origin();
            for (int axis = 0; axis < 3; ++axis)
                for (double a : offsets)
                    for (double b : {-1.0, 4.0, 8.0 - 1e-9}) {
                        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                        for (double sign : {1.0, -1.0}) {
                            Ray r;
                            r.o[axis] = sign > 0 ? check.m.lo[axis] - 5 : check.m.hi[axis] + 5;
                            r.o[u] = o[u] + a;
                            r.o[v] = o[v] + b;
                            r.d = Vec3(0.0);
                            r.d[axis] = sign;
                            check.expectSandwiched(r, "axis-parallel beside leaf");
                            // Slightly oblique: grazes the same faces along the way.
                            Ray g = r;
                            g.d[u] = 1e-4;
                            check.expectSandwiched(g, "grazing beside leaf");
                            // Starting inside the leaf's box.
                            Ray in = r;
                            in.o[axis] = o[axis] + 3.25;
                            check.expectSandwiched(in, "inside start");
                            if (::testing::Test::HasFatalFailure()) return;
                        }
                    }
        }
        ASSERT_GT(count, kLeaves / 2);
    }
}

TEST(HddaWalkPath, DiagonalRaysThroughSlotCorners) {
    // Rays through the corners shared by eight slots (x, y, z all multiples of 8, or one
    // voxel below), where the neighbour rule must look up in two or three axes at once.
    const FloatTree tree = makeTree(Pattern::Dense, 5);
    for (Under under : {Under::Hdda, Under::BrickMap}) {
        Checked check{tree, under};
        const Coord node(128, 0, -128);
        for (int i = 0; i <= 16; i += 2)
            for (double off : {0.0, -1.0, -0.5, 1e-7}) {
                for (const Vec3 d : {Vec3(1, 1, 1), Vec3(1, -1, 1), Vec3(1, 1, 0), Vec3(0, 1, -1), Vec3(-1, -1, -1)}) {
                    const Vec3 p(node.x() + i * 8 + off, node.y() + i * 8 + off, node.z() + i * 8 + off);
                    check.expectSandwiched(Ray{p - d * 300.0, d}, "through slot corners");
                    check.expectSandwiched(Ray{p, d}, "from a slot corner");
                    if (::testing::Test::HasFatalFailure()) return;
                }
            }
    }
}

TEST(HddaWalkPath, FewSlotsUseDirectTestsAndAgree) {
    // The same criterion on nodes with ≤ 24 occupied slots (the direct box tests), so both
    // paths are held to one definition.
    std::mt19937_64 rng(3);
    FloatTree tree(0.0f);
    std::uniform_int_distribution<int> slot(0, 15);
    for (int i = 0; i < 20; ++i) addLeaf(tree, Coord(0), Coord(slot(rng), slot(rng), slot(rng)), rng);
    for (std::size_t n : occupiedSlotsPerNode2(tree)) ASSERT_LE(n, 24u);
    Checked check{tree};
    std::uniform_real_distribution<double> pos(-40, 170), dir(-1, 1);
    for (int n = 0; n < 1000; ++n) {
        const Ray r{{pos(rng), pos(rng), pos(rng)}, {dir(rng), dir(rng), dir(rng)}};
        if (length(r.d) < 1e-3) continue;
        check.expectExact(r, "direct " + std::to_string(n));
        check.expectSandwiched(r, "direct " + std::to_string(n));
        if (::testing::Test::HasFatalFailure()) return;
    }
}

}  // namespace
}  // namespace vdbmarch
