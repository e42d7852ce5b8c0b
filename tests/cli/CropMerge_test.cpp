// --crop, --tile and `vdbmarch merge` through the real binary: windows in the EXR, pixels
// bit for bit those of the full render, tiles joined back into it, and every bad merge
// refused with a one-line error.
#include <gtest/gtest.h>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

struct Frame {
    test::CliScratch dir;
    std::string vdb = dir.file("blob.vdb");
    std::string full = dir.file("full.exr");
    std::string flags;
    explicit Frame(const std::string& extra = "") : flags(" --res 75x41 --spp 2 " + extra) {
        test::writeMovingBlob(vdb, 3);
        EXPECT_EQ(test::runCli("render " + q(vdb) + " -o " + q(full) + flags), 0);
    }
    int render(const std::string& out, const std::string& window) const {
        return test::runCli("render " + q(vdb) + " -o " + q(out) + flags + " " + window);
    }
};

/// Every row of `part`'s data window equals the same pixels of `full`, byte for byte.
::testing::AssertionResult sameWindow(const test::RawExr& part, const test::RawExr& full) {
    for (int j = part.y; j < part.y + part.height; ++j)
        if (part.row(j, part.x, part.x + part.width) != full.row(j, part.x, part.x + part.width))
            return ::testing::AssertionFailure() << "row " << j << " differs";
    return ::testing::AssertionSuccess();
}

TEST(Crop, HoldsTheFullFramesPixelsInItsDataWindow) {
    for (const char* extra : {"", "--half --light-cache off", "--traversal dda --threads 1"}) {
        Frame f(extra);
        const std::string crop = f.dir.file("crop.exr");
        ASSERT_EQ(f.render(crop, "--crop 17,5,61,40"), 0) << extra;
        const test::RawExr c = test::readRawExr(crop), full = test::readRawExr(f.full);
        ASSERT_TRUE(c.ok && full.ok);
        EXPECT_EQ(c.x, 17);
        EXPECT_EQ(c.y, 5);
        EXPECT_EQ(c.width, 44);
        EXPECT_EQ(c.height, 35);
        EXPECT_EQ(c.fullWidth, 75);
        EXPECT_EQ(c.fullHeight, 41);
        EXPECT_TRUE(sameWindow(c, full)) << extra;
        EXPECT_EQ(c.scene, full.scene);
    }
}

TEST(Crop, OutsideTheFrameIsAUsageError) {
    Frame f;
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(f.vdb) + " -o " + q(f.dir.file("c.exr")) + f.flags + " --crop 0,0,76,41",
                           nullptr, &err),
              2);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "outside the 75x41 frame")) << err;
    EXPECT_EQ(test::runCli("render " + q(f.vdb) + " -o " + q(f.dir.file("c.exr")) + f.flags +
                               " --crop 0,0,4,4 --tile 0/2",
                           nullptr, &err),
              2);
    EXPECT_FALSE(std::filesystem::exists(f.dir.file("c.exr")));
}

TEST(Merge, TilesJoinIntoTheFullRenderBitForBit) {
    for (const char* extra : {"", "--half"}) {
        Frame f(extra);
        std::vector<std::string> tiles;
        std::string list;
        for (int i = 0; i < 4; ++i) {
            tiles.push_back(f.dir.file("tile" + std::to_string(i) + ".exr"));
            ASSERT_EQ(f.render(tiles.back(), "--tile " + std::to_string(i) + "/4"), 0);
            list = " " + q(tiles.back()) + list;  // in any order
        }
        const test::RawExr t1 = test::readRawExr(tiles[1]);
        EXPECT_EQ(t1.y, 10);
        EXPECT_EQ(t1.height, 10);
        const std::string merged = f.dir.file("merged.exr");
        std::string err;
        ASSERT_EQ(test::runCli("merge" + list + " -o " + q(merged), nullptr, &err), 0) << err;
        const test::RawExr m = test::readRawExr(merged), full = test::readRawExr(f.full);
        EXPECT_EQ(m.pixels, full.pixels) << extra;
        EXPECT_EQ(m.format, full.format);
        EXPECT_EQ(m.scene, full.scene);
        EXPECT_EQ(m.x, 0);
        EXPECT_EQ(m.width, 75);
        EXPECT_EQ(m.height, 41);
    }
}

TEST(Merge, CropsOfAnyShapeJoinToo) {
    Frame f;
    const std::vector<std::string> crops = {"0,0,30,41", "30,0,75,20", "30,20,75,41"};
    std::string list;
    for (std::size_t i = 0; i < crops.size(); ++i) {
        const std::string out = f.dir.file("c" + std::to_string(i) + ".exr");
        ASSERT_EQ(f.render(out, "--crop " + crops[i]), 0);
        list += " " + q(out);
    }
    ASSERT_EQ(test::runCli("merge" + list + " -o " + q(f.dir.file("m.exr"))), 0);
    EXPECT_EQ(test::readRawExr(f.dir.file("m.exr")).pixels, test::readRawExr(f.full).pixels);
}

TEST(Merge, RefusesTilesThatDoNotMakeOneFrame) {
    Frame f;
    for (int i = 0; i < 3; ++i) ASSERT_EQ(f.render(f.dir.file("t" + std::to_string(i) + ".exr"), "--tile " + std::to_string(i) + "/3"), 0);
    ASSERT_EQ(test::runCli("render " + q(f.vdb) + " -o " + q(f.dir.file("other.exr")) + f.flags + " --g 0.5 --tile 2/3"), 0);
    ASSERT_EQ(test::runCli("render " + q(f.vdb) + " -o " + q(f.dir.file("half.exr")) + f.flags + " --half --tile 2/3"), 0);
    ASSERT_EQ(f.render(f.dir.file("wide.exr"), "--crop 0,10,75,30"), 0);
    const std::string t0 = q(f.dir.file("t0.exr")), t1 = q(f.dir.file("t1.exr")), t2 = q(f.dir.file("t2.exr"));
    const std::string out = q(f.dir.file("m.exr"));
    struct Case {
        std::string args;
        int code;
        std::string says;
    };
    const std::vector<Case> cases = {
        {"merge " + t0 + " " + t1 + " -o " + out, 3, "a tile is missing"},
        {"merge " + t0 + " " + t1 + " " + t2 + " " + t2 + " -o " + out, 3, "overlap"},
        {"merge " + t0 + " " + t1 + " " + q(f.dir.file("wide.exr")) + " -o " + out, 3, "overlap"},
        {"merge " + t0 + " " + t1 + " " + q(f.dir.file("other.exr")) + " -o " + out, 3, "its scene"},
        {"merge " + t0 + " " + t1 + " " + q(f.dir.file("half.exr")) + " -o " + out, 3, "pixel type"},
        {"merge " + t0 + " " + t1 + " " + q(f.dir.file("missing.exr")) + " -o " + out, 3, "missing.exr"},
        {"merge " + t0 + " " + t1 + " " + q(f.vdb) + " -o " + out, 3, "blob.vdb"},
        {"merge " + t0 + " " + t1 + " " + t2 + " -o " + q(f.dir.file("m.png")), 2, ".exr"},
        {"merge " + t0 + " " + t1 + " " + t2 + " -o " + q(f.dir.file("no/such/dir/m.exr")), 4, "m.exr"},
        {"merge -o " + out, 2, "tiles"},
    };
    for (const Case& c : cases) {
        std::string err;
        EXPECT_EQ(test::runCli(c.args, nullptr, &err), c.code) << c.args << "\n" << err;
        EXPECT_TRUE(test::isOneErrorLine(err)) << c.args;
        EXPECT_TRUE(contains(err, c.says)) << c.args << "\n" << err;
    }
    EXPECT_FALSE(std::filesystem::exists(f.dir.file("m.exr")));
    EXPECT_TRUE(test::filesContaining(f.dir.path(), ".vdbmarch-tmp").empty());
}

}  // namespace
}  // namespace vdbmarch
