// BrickMap::spans against a brute-force walk along each ray: every stretch of a ray inside
// an occupied brick lies in a span, every span lies in occupied bricks, spans come sorted
// and disjoint (also through blocks whose bricks are all occupied); and a box too large for a bit per brick leaves the map empty.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "vdbmarch/engine/majorant/BrickMap.h"

namespace vdbmarch {
namespace {

using Brick = BrickMap::Brick;

Brick brickOf(const Vec3& p) {
    return {{int(std::floor(p.x)) & ~7, int(std::floor(p.y)) & ~7, int(std::floor(p.z)) & ~7}};
}

bool inside(const SpanList& spans, double t, double tol) {
    return std::any_of(spans.begin(), spans.end(), [&](const Span& s) { return t >= s.t0 - tol && t <= s.t1 + tol; });
}

TEST(BrickMap, SpansCoverTheOccupiedBricksAndNothingElse) {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 10; ++trial) {
        // Sparse random bricks over 24³ brick slots straddling the origin (several blocks);
        // from trial 8 on, every brick of [−12, 4)³ too: eight blocks of 8³ bricks all
        // occupied, which the map gives as one span each.
        std::set<Brick> occupied;
        std::bernoulli_distribution on(trial % 2 ? 0.02 : 0.3);
        for (int i = -12; i < 12; ++i)
            for (int j = -12; j < 12; ++j)
                for (int k = -12; k < 12; ++k)
                    if (on(rng) || (trial >= 8 && i < 4 && j < 4 && k < 4)) occupied.insert({{8 * i, 8 * j, 8 * k}});
        const BrickMap map(std::vector<Brick>(occupied.begin(), occupied.end()));
        ASSERT_FALSE(map.empty());
        std::normal_distribution<double> n(0, 1);
        std::uniform_real_distribution<double> u(-120, 120);
        SpanList spans;
        for (int r = 0; r < 300; ++r) {
            Vec3 d(n(rng), n(rng), n(rng));
            if (r % 10 == 0) d = Vec3(r % 20 ? 1 : 0, r % 20 ? 0 : 1, 0);  // axis-aligned rays too
            d = normalize(d);
            const Ray ray{Vec3(u(rng), u(rng), u(rng)) - 200.0 * d, d};
            map.spans(ray, 0, 400, spans);
            for (std::size_t s = 1; s < spans.size(); ++s) ASSERT_LT(spans[s - 1].t1, spans[s].t0) << "sorted, disjoint";
            for (double t = 0; t < 400; t += 0.05) {
                if (occupied.count(brickOf(ray.at(t)))) {
                    ASSERT_TRUE(inside(spans, t, 1e-9)) << "ray " << r << " t " << t;
                }
            }
            for (const Span& s : spans) {
                // Points well inside a span (not at a brick face) lie in occupied bricks.
                for (double t = s.t0 + 1e-6; t < s.t1 - 1e-6; t += 0.05) {
                    ASSERT_TRUE(occupied.count(brickOf(ray.at(t)))) << "ray " << r << " t " << t;
                }
            }
        }
    }
}

TEST(BrickMap, ClipsToTheRequestedInterval) {
    const BrickMap map(std::vector<Brick>{{{0, 0, 0}}, {{8, 0, 0}}, {{24, 0, 0}}});
    SpanList spans;
    map.spans(Ray{Vec3(-10, 4, 4), Vec3(1, 0, 0)}, 0, 1e9, spans);
    ASSERT_EQ(spans.size(), 2u);  // [0, 16) merged, then [24, 32)
    EXPECT_DOUBLE_EQ(spans[0].t0, 10);
    EXPECT_DOUBLE_EQ(spans[0].t1, 26);
    EXPECT_DOUBLE_EQ(spans[1].t0, 34);
    EXPECT_DOUBLE_EQ(spans[1].t1, 42);
    map.spans(Ray{Vec3(-10, 4, 4), Vec3(1, 0, 0)}, 12, 36, spans);
    ASSERT_EQ(spans.size(), 2u);
    EXPECT_DOUBLE_EQ(spans[0].t0, 12);
    EXPECT_DOUBLE_EQ(spans[1].t1, 36);
    map.spans(Ray{Vec3(-10, 40, 4), Vec3(1, 0, 0)}, 0, 1e9, spans);
    EXPECT_TRUE(spans.empty()) << "a ray beside every brick";
}

TEST(BrickMap, OriginsListTheBricksSortedAndOnce) {
    std::mt19937_64 rng(9);
    std::uniform_int_distribution<int> c(-20, 20);
    std::vector<Brick> bricks;
    for (int n = 0; n < 3000; ++n) bricks.push_back({{8 * c(rng), 8 * c(rng), 8 * c(rng)}});
    const BrickMap map(bricks);
    std::sort(bricks.begin(), bricks.end());
    bricks.erase(std::unique(bricks.begin(), bricks.end()), bricks.end());
    EXPECT_EQ(map.origins(), bricks);
    EXPECT_EQ(map.count(), bricks.size());
    EXPECT_TRUE(BrickMap().origins().empty());
}

TEST(BrickMap, AMapOverItsByteLimitIsEmpty) {
    std::vector<BrickMap::Occupied> bricks(2);
    bricks[1].origin = {{8 * 100, 0, 0}};  // a box of 101 bricks in 13 blocks, 2 occupied
    const std::uint64_t need = BrickMap::bytesFor(101, 13, 2);
    EXPECT_EQ(need, 2 * 12 + 13 + 2 * 6u);  // 2 words of bits and prefix counts, 13 block bytes, 2 boxes
    EXPECT_TRUE(BrickMap(bricks, need - 1).empty());
    const BrickMap map(bricks, need);
    ASSERT_FALSE(map.empty());
    EXPECT_EQ(map.bytes(), need);
}

TEST(BrickMap, OriginsAtBothEndsOfTheIntRange) {
    // Brick offsets from the lowest origin exceed int32 here; they are 64-bit.
    const int far = (1 << 30) - 8;
    const std::vector<Brick> bricks{{{-(1 << 30), 0, 0}}, {{far, 0, 0}}};
    const BrickMap map(bricks);
    ASSERT_FALSE(map.empty());
    EXPECT_EQ(map.origins(), bricks);
    SpanList spans;
    map.spans(Ray{Vec3(-2e9, 4, 4), Vec3(1, 0, 0)}, 0, 1e10, spans);
    ASSERT_EQ(spans.size(), 2u);
    EXPECT_NEAR(spans[0].t0, 2e9 - (1 << 30), 1e-3);
    EXPECT_NEAR(spans[1].t1, 2e9 + far + 8, 1e-3);
    // A box whose brick count wraps 64 bits is refused, not allocated short.
    const std::vector<Brick> wide{{{-(1 << 30), -(1 << 30), 0}}, {{far, far, 8 * 255}}};
    EXPECT_TRUE(BrickMap(wide).empty());
}

TEST(BrickMap, ABoxTooLargeForItsBitsLeavesItEmpty) {
    // Two bricks 2^10 bricks apart on each axis: 2^30 bits, over the limit.
    const int far = 8 << 10;
    const BrickMap map(std::vector<Brick>{{{0, 0, 0}}, {{far, far, far}}});
    EXPECT_TRUE(map.empty());
    EXPECT_TRUE(BrickMap(std::vector<Brick>{}).empty());
}

}  // namespace
}  // namespace vdbmarch
