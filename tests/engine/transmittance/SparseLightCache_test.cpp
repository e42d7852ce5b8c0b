// SparseLightCache on synthetic optical-depth fields: exact where trilinear is exact,
// refined where it is not, exact shadow rays where nothing passes, the same for any
// thread count, within its tolerance at points it never tested, and under `auto` no
// level paid for by every brick when a pilot shows it does not pay.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <random>

#include "vdbmarch/engine/transmittance/SparseLightCache.h"

namespace vdbmarch {
namespace {

using Field = std::function<double(const Vec3&, std::size_t)>;

/// depth() of a cache built without the near field, where none of its bricks may use one.
double farDepth(const SparseLightCache& cache, std::size_t l, const Vec3& x, SparseLightCache::Cursor& c) {
    return cache.depth(l, x, c, [](const Vec3&, std::size_t, Vec3&) -> double {
        ADD_FAILURE() << "a near-field brick in a cache built without the near field";
        return 0;
    });
}

struct Built {
    SparseLightCache cache;
    std::uint64_t calls = 0;
};

std::vector<SparseLightCache::Brick> slab(int bricksX, int bricksY, int bricksZ) {
    std::vector<SparseLightCache::Brick> out;
    for (int x = 0; x < bricksX; ++x)
        for (int y = 0; y < bricksY; ++y)
            for (int z = 0; z < bricksZ; ++z) out.push_back({{8 * x - 8, 8 * y, 8 * z}});
    return out;
}

void build(Built& b, const Field& f, std::size_t lights, std::vector<SparseLightCache::Brick> bricks,
           int threads = 2, SparseLightCache::Settings s = {}) {
    std::atomic<std::uint64_t> calls{0};
    tbb::task_arena arena(threads);
    arena.execute([&] {
        b.cache.build(std::move(bricks), lights, s, [&] {
            return [&](const Vec3& p, std::size_t l) {
                ++calls;
                return f(p, l);
            };
        });
    });
    b.calls = calls;
}

Vec3 randomPointIn(std::mt19937_64& rng, const Vec3& lo, const Vec3& hi) {
    std::uniform_real_distribution<double> u(0, 1);
    return Vec3(lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y), lo.z + u(rng) * (hi.z - lo.z));
}

TEST(SparseLightCache, ALinearFieldStaysAtTheCoarsestLevelAndIsReproduced) {
    const Field f = [](const Vec3& p, std::size_t) { return 0.5 + 0.01 * p.x - 0.02 * p.y + 0.03 * p.z; };
    Built b;
    build(b, f, 1, slab(3, 2, 2));
    const auto& st = b.cache.stats();
    EXPECT_EQ(st.bricks, 12u);
    EXPECT_EQ(st.perLevel[0], 12u);
    EXPECT_EQ(st.shadowRays, b.calls);
    // The 8-voxel corners (4·3·3 = 36) and every 4-voxel test point (7·5·5 = 175 in all).
    EXPECT_EQ(b.calls, 175u);
    std::mt19937_64 rng(3);
    SparseLightCache::Cursor c;
    for (int n = 0; n < 2000; ++n) {
        const Vec3 p = randomPointIn(rng, Vec3(-8, 0, 0), Vec3(16, 16, 16));
        EXPECT_NEAR(farDepth(b.cache, 0, p, c), f(p, 0), 2e-6) << p.x << "," << p.y << "," << p.z;
    }
}

TEST(SparseLightCache, RefinesWhereTheFieldCurvesAndMeetsItsToleranceBetweenTests) {
    // A Gaussian shadow of 3 voxels' width: steep, so bricks near it refine.
    const double sigmaT = 2.0;
    const Field f = [](const Vec3& p, std::size_t) {
        return 1.5 * std::exp(-((p.x - 5) * (p.x - 5) + (p.y - 9) * (p.y - 9)) / 18.0);
    };
    SparseLightCache::Settings s;
    s.sigmaTMax = sigmaT;
    Built b;
    build(b, f, 1, slab(4, 3, 1), 2, s);
    const auto& st = b.cache.stats();
    EXPECT_GT(st.perLevel[1] + st.perLevel[2] + st.perLevel[3], 0u) << "some bricks refine";
    EXPECT_GT(st.perLevel[0], 0u) << "far bricks stay coarse";
    std::mt19937_64 rng(5);
    SparseLightCache::Cursor c;
    double worst = 0;
    for (int n = 0; n < 20000; ++n) {
        const Vec3 p = randomPointIn(rng, Vec3(-8, 0, 0), Vec3(24, 24, 8));
        double d = farDepth(b.cache, 0, p, c);
        if (d < 0) d = f(p, 0);
        const double te = std::exp(-sigmaT * f(p, 0)), ti = std::exp(-sigmaT * d);
        worst = std::max(worst, std::abs(ti - te) / std::max(te, s.floorT));
    }
    std::printf("worst relative transmittance error between tests: %.2e (tolerance %.0e)\n", worst, s.tolerance);
    EXPECT_LT(worst, 3 * s.tolerance);  // tests bound it at test points; between them it stays near
}

TEST(SparseLightCache, AStepNoLatticeResolvesFallsBackToExactShadowRays) {
    // τ jumps inside a voxel cell: no level passes in the bricks it crosses.
    const Field f = [](const Vec3& p, std::size_t) { return p.x > 3.3 ? 4.0 : 0.0; };
    Built b;
    build(b, f, 1, slab(3, 1, 1));
    const auto& st = b.cache.stats();
    EXPECT_EQ(st.perLevel[4], 1u) << "the brick [0, 8) holds the step";
    EXPECT_EQ(st.perLevel[0], 2u) << "the bricks either side are constant";
    SparseLightCache::Cursor c;
    EXPECT_LT(farDepth(b.cache, 0, Vec3(3.5, 2, 2), c), 0.0);
    EXPECT_NEAR(farDepth(b.cache, 0, Vec3(-3.5, 2, 2), c), 0.0, 1e-12);
    EXPECT_NEAR(farDepth(b.cache, 0, Vec3(12.5, 2, 2), c), 4.0, 1e-6);
    // Outside every brick: nothing cached.
    EXPECT_LT(farDepth(b.cache, 0, Vec3(40, 2, 2), c), 0.0);
}

TEST(SparseLightCache, TheNearFieldResolvesDepthThatCurvesInsideCells) {
    // Toward +x, τ = F(x) bends within every voxel cell (F'' up to 4.8): no lattice level
    // interpolates it, but the near field is exact across the cell, and at its exit face
    // (x = ⌊x⌋ + 1) τ is the same at all four corners, so their interpolation is too.
    auto F = [](double x) { return 2.0 + std::sin(2.2 * x); };
    const Field f = [&](const Vec3& p, std::size_t) { return F(p.x); };
    auto near = [&](const Vec3& x, std::size_t, Vec3& exit) {
        exit = Vec3(std::floor(x.x) + 1, x.y, x.z);
        return F(x.x) - F(exit.x);
    };
    Built without;
    build(without, f, 1, slab(2, 1, 1));
    EXPECT_EQ(without.cache.stats().perLevel[4], 2u) << "without the near field both bricks go exact";

    SparseLightCache cache;
    tbb::task_arena arena(2);
    arena.execute([&] {
        cache.build(slab(2, 1, 1), 1, {}, [&] { return SparseLightCache::Evaluator(f); }, {}, {},
                    [&] { return SparseLightCache::NearField(near); });
    });
    EXPECT_EQ(cache.stats().perLevel[3], 2u);
    EXPECT_EQ(cache.stats().nearField, 2u);
    std::mt19937_64 rng(11);
    SparseLightCache::Cursor c;
    for (int n = 0; n < 2000; ++n) {
        const Vec3 p = randomPointIn(rng, Vec3(-8, 0, 0), Vec3(8, 8, 8));
        EXPECT_NEAR(cache.depth(0, p, c, near), F(p.x), 2e-6) << p.x << "," << p.y << "," << p.z;
    }
}

TEST(SparseLightCache, LightsAreIndependent) {
    const Field f = [](const Vec3& p, std::size_t l) { return l == 0 ? 0.1 * p.x + 1 : (p.y > 4.5 ? 3.0 : 0.0); };
    Built b;
    build(b, f, 2, slab(1, 1, 1));
    EXPECT_EQ(b.cache.stats().bricks, 2u);
    EXPECT_EQ(b.cache.stats().perLevel[0], 1u);
    EXPECT_EQ(b.cache.stats().perLevel[4], 1u);
    SparseLightCache::Cursor c;
    EXPECT_NEAR(farDepth(b.cache, 0, Vec3(-4, 3, 3), c), 0.6, 1e-6);
    EXPECT_LT(farDepth(b.cache, 1, Vec3(-4, 3, 3), c), 0.0);
}

TEST(SparseLightCache, SameCacheForAnyThreadCount) {
    const Field f = [](const Vec3& p, std::size_t l) {
        return std::sin(0.3 * p.x + l) * std::cos(0.2 * p.y) + 1.0 + 0.05 * p.z;
    };
    // Also under `auto` with pilots (over 64 bricks, a finite limit).
    SparseLightCache::Settings pilots;
    pilots.exactRaysPerBrick = 1500;
    for (const auto& [bricks, settings] : {std::pair{slab(4, 4, 2), SparseLightCache::Settings{}},
                                           std::pair{slab(10, 8, 2), pilots}}) {
        Built one, three;
        build(one, f, 2, bricks, 1, settings);
        build(three, f, 2, bricks, 3, settings);
        for (int lvl = 0; lvl < 5; ++lvl)
            EXPECT_EQ(one.cache.stats().perLevel[lvl], three.cache.stats().perLevel[lvl]);
        EXPECT_EQ(one.calls, three.calls);
        std::mt19937_64 rng(9);
        SparseLightCache::Cursor a, c;
        for (int n = 0; n < 5000; ++n) {
            const Vec3 p = randomPointIn(rng, Vec3(-8, 0, 0), Vec3(72, 64, 16));
            for (std::size_t l = 0; l < 2; ++l) ASSERT_EQ(farDepth(one.cache, l, p, a), farDepth(three.cache, l, p, c));
        }
    }
}

TEST(SparseLightCache, UnderAutoAPilotSkipsLevelsThatDoNotPay) {
    // A field no level resolves, over enough bricks for pilots (Settings::exactRaysPerBrick
    // finite, as `--light-cache auto` sets it): each level is tried on a few bricks, fails
    // there, and the rest never pay for it. With the limit infinite (`on`) every brick
    // pays for every level. Either way every brick ends exact.
    SparseLightCache::Settings s;
    s.sigmaTMax = 2;
    const Field rough = [](const Vec3& p, std::size_t) { return 1 + 0.8 * std::sin(2.3 * p.x + 1.7 * p.y + 0.9 * p.z); };
    Built on, pilot;
    build(on, rough, 1, slab(20, 20, 1), 2, s);
    s.exactRaysPerBrick = 2000;
    build(pilot, rough, 1, slab(20, 20, 1), 2, s);
    EXPECT_EQ(on.cache.stats().perLevel[4], 400u);
    EXPECT_EQ(pilot.cache.stats().perLevel[4], 400u);
    std::printf("rays: on %llu, auto %llu\n", (unsigned long long)on.calls, (unsigned long long)pilot.calls);
    EXPECT_LT(double(pilot.calls), 0.25 * double(on.calls));

    // A linear field passes every pilot at S = 8, so every brick goes on and stays there.
    const Field linear = [](const Vec3& p, std::size_t) { return 0.5 + 0.01 * p.x - 0.02 * p.y + 0.03 * p.z; };
    Built smooth;
    build(smooth, linear, 1, slab(20, 20, 1), 2, s);
    EXPECT_EQ(smooth.cache.stats().perLevel[0], 400u);
    SparseLightCache::Cursor c;
    EXPECT_NEAR(farDepth(smooth.cache, 0, Vec3(100.5, 70.25, 3.5), c), linear(Vec3(100.5, 70.25, 3.5), 0), 2e-6);
}

TEST(SparseLightCache, UnderAutoABrickWithoutCameraSamplesIsNeverRefined) {
    // Per-brick E (the camera pre-pass, frame/BrickFootprint.h): the bricks of one half
    // of a slab see no camera samples (hidden, out of view), the other half many. A linear
    // field passes everywhere at S = 8, so the seen half stores S = 8 and the hidden half
    // ends exact without a ray traced for it: the rays are those of the seen bricks' points.
    const Field linear = [](const Vec3& p, std::size_t) { return 0.5 + 0.01 * p.x - 0.02 * p.y + 0.03 * p.z; };
    const std::vector<SparseLightCache::Brick> bricks = slab(20, 20, 1);  // sorted: x slowest
    SparseLightCache::Settings s;
    s.exactRaysOf.assign(bricks.size(), 0.0);
    std::size_t seen = 0;
    for (std::size_t a = 0; a < bricks.size(); ++a)
        if (bricks[a][0] < 72) s.exactRaysOf[a] = 5000, ++seen;  // the first 10 columns of bricks
    ASSERT_EQ(seen, 200u);
    Built gated, all;
    build(gated, linear, 1, bricks, 2, s);
    build(all, linear, 1, bricks, 2, SparseLightCache::Settings{});
    EXPECT_EQ(gated.cache.stats().perLevel[0], 200u);
    EXPECT_EQ(gated.cache.stats().perLevel[4], 200u);
    EXPECT_EQ(all.cache.stats().perLevel[0], 400u);
    // The S = 4 lattice (S = 8's points and its tests) over 10 × 20 bricks against 20 × 20:
    // 21 × 41 × 3 points against 41 × 41 × 3.
    EXPECT_EQ(gated.calls, 21u * 41u * 3u);
    EXPECT_EQ(all.calls, 41u * 41u * 3u);
    EXPECT_LT(double(gated.calls), 0.6 * double(all.calls));
    SparseLightCache::Cursor c;
    EXPECT_NEAR(farDepth(gated.cache, 0, Vec3(20.5, 70.25, 3.5), c), linear(Vec3(20.5, 70.25, 3.5), 0), 2e-6);
    EXPECT_LT(farDepth(gated.cache, 0, Vec3(100.5, 70.25, 3.5), c), 0.0);  // hidden: exact rays
}

TEST(SparseLightCache, OverItsMemoryBudgetEveryBrickTracesExactRays) {
    const Field f = [](const Vec3& p, std::size_t) { return 0.01 * p.x; };
    SparseLightCache::Settings s;
    s.budgetBytes = 64;
    Built b;
    build(b, f, 1, slab(2, 2, 2), 2, s);
    EXPECT_EQ(b.cache.stats().perLevel[4], 8u);
    EXPECT_EQ(b.calls, 0u);
    SparseLightCache::Cursor c;
    EXPECT_LT(farDepth(b.cache, 0, Vec3(1, 1, 1), c), 0.0);
}

}  // namespace
}  // namespace vdbmarch
