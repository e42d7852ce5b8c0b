/// @file NanoField_test.cpp
/// The NanoVDB field (engine/field/nanovdb, model.md §11) against the SparseField of the
/// same grid: a .vdb and the .nvdb NanoVDB's own nanovdb_convert makes of it, each through
/// the loader. Its values are checked against OpenVDB's BoxSampler (an independent
/// interpolation); its bricks, spans and pixels against the SparseField's, which shows
/// consistency: the same bits for every traversal, sink, estimator and thread count.
/// In-process, so the sanitizer build runs the NanoField kernels too.
#include <gtest/gtest.h>

#include <openvdb/tools/Interpolation.h>

#include <random>
#include <string>
#include <vector>

#include "support/FeatureFrames.h"
#include "support/LoadedFields.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using openvdb::math::Transform;

/// A blob of smoke (voxel 0.05) with tiles of both internal levels: a leaf-sized tile in a
/// lower node and a 128³ tile in an upper node, off the blob, each of its own density,
/// and a flame and its temperature in their own transform (read as OpenVDB fields beside
/// the native density).
openvdb::GridPtrVec pyroGrids() {
    // Scaled then translated, as vdbmarch_make_sample's: OpenVDB stores a scale-translate
    // map whose matrix it rebuilds with the scale 2 ulp off 0.05, and the .nvdb must be
    // read with that same matrix to give the .vdb's bits.
    auto xf = Transform::createLinearTransform(0.05);
    xf->postTranslate(Vec3d(-191, -127, -127) * 0.05 * 0.5);
    auto density = test::sampleFunction(xf, Vec3d(-1.1), Vec3d(1.1), test::blobDensity);  // index ≈ 95.5 ± 22
    density->setName("density");
    density->tree().addTile(1, openvdb::Coord(120, 56, 56), 0.8f, true);  // 8³ voxels beside the blob
    density->tree().addTile(2, openvdb::Coord(-256, -128, -128), 0.02f, true);  // 128³ voxels
    const openvdb::GridPtrVec fire = test::featureFire();
    return {density, fire[0], fire[1]};
}

struct Pair {
    openvdb::FloatGrid::Ptr grid;  // the density as written
    LoadedVolume vdb, nvdb;
};

const Pair& pyro() {
    static const Pair p = [] {
        const openvdb::GridPtrVec grids = pyroGrids();
        const ExtraGridNames extra{"flame", "temperature", ""};
        Pair out;
        out.grid = openvdb::gridPtrCast<openvdb::FloatGrid>(grids[0]);
        out.vdb = loadVolume(test::writeVdb("nano-pyro.vdb", grids), "density", Interpolation::Trilinear,
                             LevelSetMode::Refuse, extra);
        out.nvdb = loadVolume(test::writeNvdb("nano-pyro.nvdb", grids, "-b -c full"), "density",
                              Interpolation::Trilinear, LevelSetMode::Refuse, extra);
        return out;
    }();
    return p;
}

TEST(NanoField, TheNvdbsDensityIsANanoFieldOverTheVdbsGeometry) {
    const Pair& p = pyro();
    ASSERT_NE(test::nanoOf(p.nvdb), nullptr);
    ASSERT_TRUE(p.nvdb.emission && p.nvdb.temperature);
    const MediumGeometry &a = p.vdb.medium->geometry(), &b = p.nvdb.medium->geometry();
    EXPECT_EQ(a.activeLo, b.activeLo);
    EXPECT_EQ(a.activeHi, b.activeHi);
    EXPECT_EQ(a.activeVoxels, b.activeVoxels);
    EXPECT_EQ(b.activeLo[0], -256);  // the upper tile's corner
    EXPECT_EQ(a.voxelSize, b.voxelSize);
    for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(a.boxLo[r], b.boxLo[r]);
        EXPECT_EQ(a.boxHi[r], b.boxHi[r]);
        EXPECT_EQ(a.indexToWorld.t[r], b.indexToWorld.t[r]);
        EXPECT_EQ(a.worldToIndex.t[r], b.worldToIndex.t[r]);
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(a.indexToWorld.m[r][c], b.indexToWorld.m[r][c]);
            EXPECT_EQ(a.worldToIndex.m[r][c], b.worldToIndex.m[r][c]);
        }
    }
}

TEST(NanoField, DensitiesEqualOpenVdbsBoxSamplerAndEveryVoxelTheSparseFields) {
    const Pair& p = pyro();
    const NanoField& nano = *test::nanoOf(p.nvdb);
    auto sparse = test::sparseOf(p.vdb).sampler();
    auto sampler = nano.sampler();
    // Every voxel of the blob's leaves, their upper faces (the neighbour lookups) and both tiles.
    for (int i = 70; i < 130; ++i)
        for (int j = 38; j < 90; ++j)
            for (int k = 38; k < 90; ++k) ASSERT_EQ(sampler.voxel(i, j, k), sparse.voxel(i, j, k)) << i << "," << j << "," << k;
    EXPECT_EQ(sampler.voxel(123, 59, 59), 0.8f);
    EXPECT_EQ(sampler.voxel(-200, -100, -20), 0.02f);
    const openvdb::FloatGrid::ConstAccessor acc = p.grid->getConstAccessor();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-26.0, 34.0);
    for (int n = 0; n < 20000; ++n) {
        const Vec3 q(95.5 + u(rng), 63.5 + u(rng), 63.5 + u(rng));
        const double mine = sampler.density(q);
        const double box = openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(q.x, q.y, q.z));
        ASSERT_NEAR(mine, box, 1e-6 * std::max(1.0, box)) << q.x << "," << q.y << "," << q.z;
        ASSERT_EQ(mine, sparse.density(q));
    }
}

TEST(NanoField, BricksAndSpansAreTheSparseFields) {
    const Pair& p = pyro();
    const NanoField& nano = *test::nanoOf(p.nvdb);
    const SparseField& sparse = test::sparseOf(p.vdb);
    EXPECT_EQ(nano.bricks(), sparse.bricks());
    EXPECT_EQ(nano.brickBound(), sparse.brickBound());
    const MediumGeometry& g = nano.geometry();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    SpanList a, b;
    int hits = 0;
    for (int n = 0; n < 3000; ++n) {
        // From around the blob's box (index ≈ 95.5 ± 22) through it, or past it.
        const Vec3 centre(95.5, 63.5, 63.5), half(30, 30, 30);
        Ray ray;
        ray.o = centre + Vec3(4 * half.x * u(rng), 4 * half.y * u(rng), 4 * half.z * u(rng));
        const Vec3 target = centre + Vec3(half.x * u(rng), half.y * u(rng), half.z * u(rng));
        ray.d = normalize(target - ray.o);
        double t0 = 0, t1 = 1e9;
        if (!clipToBox(ray, g.boxLo, g.boxHi, t0, t1)) continue;
        nano.spans(ray, t0, t1, a);
        sparse.spans(ray, t0, t1, b);
        ASSERT_EQ(a.size(), b.size()) << n;
        for (std::size_t s = 0; s < a.size(); ++s) ASSERT_TRUE(a[s].t0 == b[s].t0 && a[s].t1 == b[s].t1) << n;
        hits += !a.empty();
        nano.coarseSpans(ray, t0, t1, a);
        sparse.coarseSpans(ray, t0, t1, b);
        ASSERT_EQ(a.size(), b.size()) << n;
        for (std::size_t s = 0; s < a.size(); ++s) ASSERT_TRUE(a[s].t0 == b[s].t0 && a[s].t1 == b[s].t1) << n;
    }
    EXPECT_GT(hits, 1000);  // most rays cross some density
}

using test::Frame;
using test::Sink;

Frame render(const LoadedVolume& v, const RenderSettings& s, Sink sink, int threads) {
    return test::renderFrame(v.fields(), s, sink, threads);
}

TEST(NanoField, RendersTheSparseFieldsBitsForEverySinkTraversalAndEstimator) {
    const Pair& p = pyro();
    // Every sink under both traversals, each traversal with the other's estimator too on
    // the beauty: the sinks read the samples, never how they were found or shadowed.
    for (const Sink sink : {Sink::Beauty, Sink::Layers, Sink::Deep, Sink::LayersDeep})
        for (const Traversal t : {Traversal::Hdda, Traversal::Dda})
            for (const ShadowEstimator est : {ShadowEstimator::Exact, ShadowEstimator::Lattice}) {
                const bool paired = (t == Traversal::Hdda) == (est == ShadowEstimator::Exact);
                if (!paired && sink != Sink::Beauty) continue;
                SCOPED_TRACE(std::to_string(int(sink)) + " " + toString(t) + " " + toString(est));
                RenderSettings s = test::featureScene(true);
                s.render.traversal = t;
                s.render.shadow_estimator = est;
                s.render.light_cache = LightCacheMode::Off;
                const Frame nano = render(p.nvdb, s, sink, 2);
                EXPECT_GT(nano.peak, 0.05);
                EXPECT_TRUE(test::sameBits(nano, render(p.vdb, s, sink, 2)));
            }
}

TEST(NanoField, TheLightCacheAndGreyExtinctionGiveTheSparseFieldsBits) {
    const Pair& p = pyro();
    for (const bool grey : {false, true}) {
        RenderSettings s = test::featureScene(true);
        s.render.traversal = Traversal::Hdda;
        s.render.light_cache = LightCacheMode::On;
        if (grey) s.medium.sigma_s = s.medium.sigma_a = Rgb(2.0);
        SCOPED_TRACE(grey ? "grey" : "rgb");
        EXPECT_TRUE(test::sameBits(render(p.nvdb, s, Sink::Beauty, 2), render(p.vdb, s, Sink::Beauty, 2)));
    }
}

TEST(NanoField, OneTwoThreeAndSevenThreadsGiveTheSameBits) {
    const Pair& p = pyro();
    RenderSettings s = test::featureScene(true);
    s.render.traversal = Traversal::Hdda;
    const Frame one = render(p.nvdb, s, Sink::LayersDeep, 1);
    for (const int threads : {2, 3, 7}) EXPECT_TRUE(test::sameBits(one, render(p.nvdb, s, Sink::LayersDeep, threads))) << threads;
}

}  // namespace
}  // namespace vdbmarch
