/// @file BrickFootprint_test.cpp
/// The camera pre-pass of `--light-cache auto` (engine/frame/BrickFootprint.h): its
/// per-brick samples add up to the closed-form count of camera samples with d > 0 over
/// every pixel of a thin slab, and a brick behind an opaque layer or outside the view
/// gets none.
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

}  // namespace
}  // namespace vdbmarch
