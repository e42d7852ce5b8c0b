/// @file BrickFootprint_test.cpp
/// The camera pre-pass of `--light-cache auto` (engine/frame/BrickFootprint.h): its
/// per-brick samples add up to the closed-form count of camera samples with d > 0 over
/// every pixel of a thin slab, and a brick behind an opaque layer or outside the view
/// gets none; seenBricks() adds exactly the 26 neighbours of the bricks it saw.
#include <gtest/gtest.h>

#include <cmath>

#include "support/LoadedFields.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/frame/BrickFootprint.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;

TEST(BrickFootprint, SumsToTheSlabsCameraSamples) {
    // Voxels [0, 63]² × [0, 7] of 0.05 (voxel size 1): the trilinear density is > 0 on
    // (−1, 64)² × (−1, 8). A camera above looks down −z; every ray that crosses the slab
    // takes the samples t_k = (k + ½)·h (the pre-pass's offset) inside that box.
    const LoadedVolume v = test::loadThroughFile(test::makeBox(Coord(0, 0, 0), Coord(63, 63, 7), 0.05f), "fp-slab.vdb");
    const SparseField& field = test::sparseOf(v);
    RenderSettings scene;
    const MarchParams p = MarchParams::fromSettings(scene, field.geometry());
    ASSERT_GT(p.medium.sigmaTMin * 0.05 * 9, 0.0);
    ASSERT_LT(p.medium.sigmaTMin * 0.05 * 9 * 2, -std::log(p.minT));  // no ray stops early
    const Camera camera(Vec3(31.5, 31.5, 300), Vec3(31.5, 31.5, 0), Vec3(0, 1, 0), 20, 200, 160);
    const std::vector<BrickOrigin> bricks = field.bricks();
    const std::vector<double> e = cameraSamplesPerBrick(field, p, camera, 2, bricks);
    double total = 0;
    for (const double x : e) total += x;
    // The closed form over every pixel centre: the chord of the ray through the open box,
    // in steps of h counted from the eye at (k + ½)·h.
    double want = 0;
    for (int py = 0; py < 160; ++py)
        for (int px = 0; px < 200; ++px) {
            const Vec3 d = camera.direction(px + 0.5, py + 0.5);
            double t0 = 0, t1 = 1e300;
            const double lo[3] = {-1, -1, -1}, hi[3] = {64, 64, 8};
            for (int a = 0; a < 3; ++a) {
                const double ta = (lo[a] - camera.eye()[a]) / d[a], tb = (hi[a] - camera.eye()[a]) / d[a];
                t0 = std::max(t0, std::min(ta, tb));
                t1 = std::min(t1, std::max(ta, tb));
            }
            if (t1 > t0) want += 2 * (std::floor(t1 / p.h - 0.5) - std::ceil(t0 / p.h - 0.5) + 1);
        }
    std::printf("pre-pass %.0f camera samples with d > 0, closed form %.0f (stride %d)\n", total, want,
                footprintStride(200, 160));
    ASSERT_GT(want, 1e5);
    EXPECT_NEAR(total, want, 0.03 * want);  // one ray in 16 stands for its 4 × 4 pixels
}

TEST(BrickFootprint, NothingBehindAnOpaqueLayerOrOutOfView) {
    // An opaque top layer (T < 1e-4 within its first voxel), a layer under it, and a box far
    // to the side of the view.
    auto grid = test::makeBox(Coord(0, 0, 40), Coord(63, 63, 47), 40.0f);
    auto acc = grid->getAccessor();
    for (int x = 0; x < 64; ++x)
        for (int y = 0; y < 64; ++y)
            for (int z = 0; z < 8; ++z) acc.setValueOn(Coord(x, y, z), 1.0f);
    for (int x = 1000; x < 1008; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) acc.setValueOn(Coord(x, y, z), 1.0f);
    const LoadedVolume v = test::loadThroughFile(grid, "fp-layers.vdb");
    const SparseField& field = test::sparseOf(v);
    RenderSettings scene;
    const MarchParams p = MarchParams::fromSettings(scene, field.geometry());
    ASSERT_LT(std::exp(-p.medium.sigmaTMin * 40 * 1.0), p.minT);
    const Camera camera(Vec3(31.5, 31.5, 300), Vec3(31.5, 31.5, 0), Vec3(0, 1, 0), 20, 200, 160);
    const std::vector<BrickOrigin> bricks = field.bricks();
    const std::vector<double> e = cameraSamplesPerBrick(field, p, camera, 1, bricks);
    double top = 0, under = 0, aside = 0;
    for (std::size_t b = 0; b < bricks.size(); ++b) {
        if (bricks[b][0] >= 992) aside += e[b];
        else if (bricks[b][2] >= 32) top += e[b];
        else under += e[b];
    }
    EXPECT_GT(top, 1e4);
    EXPECT_EQ(under, 0.0);
    EXPECT_EQ(aside, 0.0);
}

TEST(BrickFootprint, ABrickBesideASeenOneIsSeen) {
    // Brick (8, 8, 8) has samples; its face, edge and corner neighbours are seen, a brick
    // two bricks away is not, and neither is one whose only seen neighbour has none.
    const std::vector<BrickOrigin> bricks = {
        {{0, 0, 0}}, {{0, 8, 8}}, {{8, 8, 8}}, {{8, 8, 16}}, {{8, 16, 16}}, {{16, 16, 16}}, {{24, 8, 8}}, {{32, 32, 32}}};
    std::vector<double> samples(bricks.size(), 0.0);
    samples[2] = 40;
    const std::vector<std::uint8_t> seen = seenBricks(bricks, samples);
    const std::vector<std::uint8_t> want = {1, 1, 1, 1, 1, 1, 0, 0};
    EXPECT_EQ(seen, want);
}

TEST(BrickFootprint, UnderAutoTheShellBetweenThePrePassRaysIsCached) {
    // A thin spherical shell seen at 96×54: its bricks project to about 1.5 pixels, so
    // the pre-pass (every 4th pixel) misses many that the camera's rays reach.
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto acc = grid->getAccessor();
    for (int x = -60; x <= 60; ++x)
        for (int y = -60; y <= 60; ++y)
            for (int z = -60; z <= 60; ++z) {
                const double r = std::sqrt(double(x) * x + double(y) * y + double(z) * z);
                if (r > 56 && r < 58) acc.setValueOn(Coord(x, y, z), 0.5f);
            }
    const LoadedVolume v = test::loadThroughFile(grid, "fp-shell.vdb");
    const SparseField& field = test::sparseOf(v);
    RenderSettings scene;
    const MarchParams p = MarchParams::fromSettings(scene, field.geometry());
    const Camera camera(Vec3(0, 0, 400), Vec3(0, 0, 0), Vec3(0, 1, 0), 40, 96, 54);
    const std::vector<BrickOrigin> bricks = field.bricks();
    const std::vector<double> e = cameraSamplesPerBrick(field, p, camera, 1, bricks);
    const std::vector<std::uint8_t> seen = seenBricks(bricks, e);
    // Every camera sample with d > 0 of every pixel, and the bricks they fall in.
    std::vector<double> reached(bricks.size(), 0.0);
    auto sampler = field.sampler();
    for (int py = 0; py < 54; ++py)
        for (int px = 0; px < 96; ++px) {
            const Vec3 dir = camera.direction(px + 0.5, py + 0.5);
            const Ray ray{p.geometry.worldToIndex.apply(camera.eye()), p.geometry.worldToIndex.applyLinear(dir)};
            for (double t = 0.5 * p.h; t < 1000; t += p.h) {
                const Vec3 x = ray.at(t);
                if (!(sampler.density(x) > 0)) continue;
                const BrickOrigin b = brickOf(floorInt(x.x), floorInt(x.y), floorInt(x.z));
                const auto it = std::lower_bound(bricks.begin(), bricks.end(), b);
                if (it != bricks.end() && *it == b) reached[std::size_t(it - bricks.begin())] += 1;
            }
        }
    double total = 0, missedByPrePass = 0, missed = 0;
    int bricksMissedByPrePass = 0, bricksMissed = 0;
    for (std::size_t b = 0; b < bricks.size(); ++b) {
        total += reached[b];
        if (!(reached[b] > 0)) continue;
        if (!(e[b] > 0)) {
            missedByPrePass += reached[b];
            ++bricksMissedByPrePass;
        }
        if (!seen[b]) {
            missed += reached[b];
            ++bricksMissed;
        }
    }
    std::printf("camera samples in bricks the pre-pass missed: %.2f %% (%d bricks); not seen: %.2f %% (%d bricks)\n",
                100 * missedByPrePass / total, bricksMissedByPrePass, 100 * missed / total, bricksMissed);
    ASSERT_GT(missedByPrePass, 0.2 * total);  // the case this guards against
    // What is left are bricks the shell's silhouette grazes, reached by few samples.
    EXPECT_LT(missed, 0.01 * total);
}

}  // namespace
}  // namespace vdbmarch
