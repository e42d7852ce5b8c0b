// Media whose sizes once overflowed (issue #5 item 4), rendered through the library: two
// active voxels 4194301 voxels apart (a 2⁶⁶-point lattice), refusals of allocations over
// the memory budget, and index boxes at the int32 limits.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "support/ImageCompare.h"
#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

constexpr int kIntMin = std::numeric_limits<int>::min();
constexpr int kIntMax = std::numeric_limits<int>::max();

openvdb::FloatGrid::Ptr voxels(const std::vector<openvdb::Coord>& at, float value = 1.0f) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    for (const auto& c : at) grid->tree().setValueOn(c, value);
    return grid;
}

const LoadedVolume& twoFarVoxels() {
    static const LoadedVolume v =
        test::loadThroughFile(voxels({openvdb::Coord(0), openvdb::Coord(4194301)}), "two-far-voxels.vdb");
    return v;
}

/// The sparse medium of `grid` with a unit transform, built as the loader builds it but
/// without the loader's own range checks (the file pre-read refuses root nodes beyond
/// ±2²⁸), so that the renderer's check for library callers is what is under test.
std::shared_ptr<SparseField> inMemory(const openvdb::FloatGrid::Ptr& grid) {
    MediumGeometry g;
    const openvdb::CoordBBox bb = grid->evalActiveVoxelBoundingBox();
    for (int i = 0; i < 3; ++i) {
        g.activeLo[i] = bb.min()[i];
        g.activeHi[i] = bb.max()[i];
    }
    g.activeVoxels = grid->activeVoxelCount();
    g.setSupport(Interpolation::Trilinear);
    return std::make_shared<SparseField>(grid, g);
}

bool sane(const Image& im) {
    for (std::size_t i = 0; i < im.values.size(); ++i) {
        const float x = im.values[i];
        if (!std::isfinite(x) || x < 0 || (i % 4 == 3 && x > 1)) return false;
    }
    return true;
}

float maxAlpha(const Image& im) {
    float a = 0;
    for (std::size_t i = 3; i < im.values.size(); i += 4) a = std::max(a, im.values[i]);
    return a;
}

TEST(FarMedia, TwoFarVoxelsRenderWithTheHddaQuickly) {
    const LoadedVolume& v = twoFarVoxels();
    ASSERT_EQ(v.medium->geometry().activeHi[0], 4194301);
    RenderSettings s;  // every default: 640x360, the camera framing all of M
    const auto start = std::chrono::steady_clock::now();
    const RenderOutput out = renderImage(s, *v.medium, RenderOptions{});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_FALSE(out.stats.traversal.dense) << out.stats.traversal.reason;
    EXPECT_LT(out.stats.traversal.occupancy, 1e-15);
    EXPECT_LT(seconds, 20.0);  // measured ~0.1 s: nearly every ray misses both leaves
    EXPECT_TRUE(sane(out.image));
}

TEST(FarMedia, TwoFarVoxelsCloseUpShowsTheNearVoxel) {
    RenderSettings s;
    s.camera.eye = Vec3(2.0, 1.5, 9.0);
    s.camera.lookat = Vec3(0.0);
    s.camera.width = 48;
    s.camera.height = 32;
    const RenderOutput out = renderImage(s, *twoFarVoxels().medium, RenderOptions{});
    EXPECT_TRUE(sane(out.image));
    EXPECT_GT(maxAlpha(out.image), 0.05f);  // the voxel at the origin is in view
}

TEST(FarMedia, ImpossibleAllocationsAreUsageErrorsNamingBytesAndBudget) {
    RenderSettings s;
    s.camera.width = 16;
    s.camera.height = 12;
    auto expectRefused = [&](RenderSettings scene, EngineProblem problem) {
        try {
            renderImage(scene, *twoFarVoxels().medium, RenderOptions{});
            ADD_FAILURE() << "the dense copy was accepted";
        } catch (const EngineError& e) {
            const std::string m = e.what();
            EXPECT_EQ(e.exitCode(), 2) << m;
            EXPECT_EQ(e.problem(), problem) << m;
            EXPECT_NE(m.find("4194304x4194304x4194304"), std::string::npos) << m;
            EXPECT_NE(m.find("18446744073709551615 bytes"), std::string::npos) << m;  // saturated, not wrapped
            EXPECT_NE(m.find("memory budget"), std::string::npos) << m;
        }
    };
    RenderSettings dda = s;
    dda.render.traversal = Traversal::Dda;
    expectRefused(dda, EngineProblem::DenseCopyOverBudget);
    // The light cache follows the active voxels: two far voxels need a few bricks.
    RenderSettings cache = s;
    cache.render.light_cache = LightCacheMode::On;
    const RenderOutput out = renderImage(cache, *twoFarVoxels().medium, RenderOptions{});
    EXPECT_TRUE(sane(out.image));
    EXPECT_GT(out.stats.lightCache.bricks, 0u);
    EXPECT_LE(out.stats.lightCache.bricks, 16u);
}

TEST(FarMedia, IndexBoxesAtTheIntLimitsAreInputErrors) {
    // Like shared/fuzz's file with a root child at INT_MIN, and its mirror image at INT_MAX:
    // refused instead of overflowing (UBSan) and rendering black. (Files are refused earlier,
    // by the loader's pre-read; this is the renderer's own check for library callers.)
    for (const auto& at : {std::vector<openvdb::Coord>{openvdb::Coord(kIntMin, 0, 0), openvdb::Coord(kIntMin + 5, 3, 3)},
                           std::vector<openvdb::Coord>{openvdb::Coord(0, 5, kIntMax), openvdb::Coord(3, 3, kIntMax - 3)}}) {
        const auto medium = inMemory(voxels(at));
        RenderSettings s;
        s.camera.width = 16;
        s.camera.height = 12;
        try {
            renderImage(s, *medium, RenderOptions{});
            ADD_FAILURE() << "a box at the int32 limit was rendered";
        } catch (const EngineError& e) {
            // The engine names the problem; the pipeline adds the file and grid (EngineMessages).
            EXPECT_EQ(e.kind(), ErrorKind::Input) << e.what();
            EXPECT_EQ(e.problem(), EngineProblem::GridIndexRange) << e.what();
            EXPECT_NE(std::string(e.what()).find("32-bit index limits"), std::string::npos) << e.what();
        }
    }
}

TEST(FarMedia, BoxJustInsideTheMarginRendersLikeAtTheOrigin) {
    // A 6³ box as close to INT_MIN as allowed renders with both traversals, identically, and
    // like the same box at the origin (to the rounding of coordinates near 2³¹).
    const int a = kIntMin + MediumGeometry::kIndexMargin;
    auto box = [](int lo) {
        std::vector<openvdb::Coord> at;
        for (int x = 0; x < 6; ++x)
            for (int y = 0; y < 6; ++y)
                for (int z = 0; z < 6; ++z) at.push_back(openvdb::Coord(lo + x, y, z));
        return at;
    };
    const auto far = inMemory(voxels(box(a), 0.5f)), home = inMemory(voxels(box(0), 0.5f));
    auto render = [](const SparseField& m, Traversal t) {
        RenderSettings s;
        s.camera.width = 48;
        s.camera.height = 32;
        s.render.spp = 4;
        s.render.traversal = t;
        return renderImage(s, m, RenderOptions{}).image;
    };
    const Image h = render(*far, Traversal::Hdda), d = render(*far, Traversal::Dda), o = render(*home, Traversal::Hdda);
    ASSERT_EQ(0, std::memcmp(h.values.data(), d.values.data(), h.values.size() * sizeof(float)));
    EXPECT_GT(maxAlpha(h), 0.1f);
    EXPECT_LT(test::relativeRmse(h, o), 1e-3);
}

}  // namespace
}  // namespace vdbmarch
