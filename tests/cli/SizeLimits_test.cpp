/// @file SizeLimits_test.cpp
/// The real binary on media whose sizes once overflowed (issue #5 item 4): two active
/// voxels 4194301 voxels apart segfaulted (exit 139) in a wrapped dense copy; now they
/// render with the HDDA, and impossible allocations are refused with exit 2 on one line
/// naming the bytes and the budget.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

namespace {

using namespace vdbmarch;
using test::CliScratch;
using test::contains;
using test::q;

struct FarVoxels {
    CliScratch dir;
    std::string vdb = dir.file("far.vdb");
    std::string exr = dir.file("far.exr");
    explicit FarVoxels(const std::vector<openvdb::Coord>& at = {openvdb::Coord(0), openvdb::Coord(4194301)}) {
        openvdb::initialize();
        auto grid = openvdb::FloatGrid::create(0.0f);
        grid->setName("density");
        grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        for (const auto& c : at) grid->tree().setValueOn(c, 1.0f);
        openvdb::io::File f(vdb);
        f.write({grid});
        f.close();
    }
};

TEST(CliSizeLimits, TwoFarVoxelsRenderQuicklyToASaneImage) {
    FarVoxels fx;
    // Default settings: M's diagonal is 7.3 million voxels, but the per-ray cap counts only
    // the reach of the two voxels' leaves (RenderLimits), which is what a ray can cross.
    const test::CliRun r = test::runGuarded("render " + q(fx.vdb) + " -o " + q(fx.exr) + " -v", 120);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_LT(r.seconds, 30.0);
    EXPECT_TRUE(contains(r.err, "traversal: hdda")) << r.err;
    auto in = OIIO::ImageInput::open(fx.exr);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec spec = in->spec();
    ASSERT_EQ(spec.nchannels, 4);
    std::vector<float> px(std::size_t(spec.width) * spec.height * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
    for (std::size_t i = 0; i < px.size(); ++i) {
        ASSERT_TRUE(std::isfinite(px[i]) && px[i] >= 0) << i << ": " << px[i];
        if (i % 4 == 3) {
            ASSERT_LE(px[i], 1.0f);
        }
    }
}

TEST(CliSizeLimits, ImpossibleDenseCopyIsExit2NamingBytesAndBudget) {
    FarVoxels fx;
    for (const std::string flag : {"--traversal dda", "--traversal dda --light-cache on"}) {
        const test::CliRun r =
            test::runGuarded("render " + q(fx.vdb) + " -o " + q(fx.exr) + " --res 16x12 " + flag, 60);
        EXPECT_EQ(r.code, 2) << flag << ": " << r.err;
        EXPECT_TRUE(test::isOneErrorLine(r.err)) << flag;
        EXPECT_TRUE(contains(r.err, "--traversal dda")) << r.err;
        EXPECT_TRUE(contains(r.err, "bytes")) << r.err;
        EXPECT_TRUE(contains(r.err, "memory budget")) << r.err;
        EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
    }
}

TEST(CliSizeLimits, ForcedDenseCopyOverASmallBudgetIsExit2) {
    // Voxels at 0 and 15: the dense copy of 18³ lattice points (28 KB) fits any normal
    // budget, not one of 16 KiB; a 16x12 frame (3 KiB of film) does, so the copy is refused.
    FarVoxels fx({openvdb::Coord(0), openvdb::Coord(15)});
    const std::string args = "render " + q(fx.vdb) + " -o " + q(fx.exr) + " --res 16x12 --traversal dda";
    ASSERT_EQ(test::runGuarded(args, 60).code, 0);
    std::filesystem::remove(fx.exr);
    ::setenv("VDBMARCH_MEMORY_BUDGET", "16K", 1);
    const test::CliRun r = test::runGuarded(args, 60);
    ::unsetenv("VDBMARCH_MEMORY_BUDGET");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(test::isOneErrorLine(r.err));
    EXPECT_TRUE(contains(r.err, "--traversal dda")) << r.err;
    EXPECT_TRUE(contains(r.err, "16384 bytes")) << r.err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

TEST(CliSizeLimits, IndexBoxAtIntMinIsAnInputErrorOnOneLine) {
    // shared/fuzz's child origin at INT_MIN rendered black with exit 0 after a signed
    // overflow. The loader's pre-read or the renderer's index-range check refuses it.
    FarVoxels fx({openvdb::Coord(std::numeric_limits<int>::min(), 0, 0),
                  openvdb::Coord(std::numeric_limits<int>::min() + 4, 2, 2)});
    const test::CliRun r = test::runGuarded("render " + q(fx.vdb) + " -o " + q(fx.exr) + " --res 16x12", 60);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_TRUE(test::isOneErrorLine(r.err));
    EXPECT_TRUE(contains(r.err, "far.vdb")) << r.err;
    EXPECT_TRUE(contains(r.err, "-2147483648")) << r.err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

}  // namespace
