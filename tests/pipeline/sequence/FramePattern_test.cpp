#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {
namespace {

TEST(FramePattern, HashesPadToTheirCount) {
    const FramePattern p = FramePattern::parse("/cache/pyro.####.vdb", "input");
    ASSERT_TRUE(p.hasField());
    EXPECT_EQ(p.at(7), "/cache/pyro.0007.vdb");
    EXPECT_EQ(p.at(1001), "/cache/pyro.1001.vdb");
    EXPECT_EQ(p.at(123456), "/cache/pyro.123456.vdb");  // wider frames keep every digit
    EXPECT_EQ(FramePattern::parse("a.#.vdb", "x").at(42), "a.42.vdb");
}

TEST(FramePattern, PrintfAndHoudiniFields) {
    EXPECT_EQ(FramePattern::parse("a.%04d.exr", "x").at(12), "a.0012.exr");
    EXPECT_EQ(FramePattern::parse("a.%d.exr", "x").at(12), "a.12.exr");
    EXPECT_EQ(FramePattern::parse("a.$F4.exr", "x").at(12), "a.0012.exr");
    EXPECT_EQ(FramePattern::parse("a.$F.exr", "x").at(12), "a.12.exr");
    EXPECT_EQ(FramePattern::parse("a_$F3.b.exr", "x").at(5), "a_005.b.exr");
    EXPECT_FALSE(FramePattern::parse("a_$F3_b.exr", "x").hasField());  // Houdini reads the variable F3_b
}

TEST(FramePattern, TextThatIsNotAFieldStaysLiteral) {
    for (const char* literal : {"plain.vdb", "50%.vdb", "a%%d.vdb", "$FF.vdb", "$FPS.vdb", "$F_x.vdb", "$HIP/a.vdb",
                                "a%5d.vdb", "$F123.vdb"}) {
        const FramePattern p = FramePattern::parse(literal, "x");
        EXPECT_FALSE(p.hasField()) << literal;
        EXPECT_EQ(p.at(3), literal);
        EXPECT_EQ(p.match(literal), -1);
    }
}

TEST(FramePattern, HashesInAFolderNameAreLiteral) {
    EXPECT_FALSE(FramePattern::parse("renders/take#2/out.exr", "x").hasField());
    EXPECT_EQ(FramePattern::parse("take#2/out.####.exr", "x").at(7), "take#2/out.0007.exr");
    EXPECT_EQ(FramePattern::parse("shots/$F4/out.exr", "x").at(7), "shots/0007/out.exr");  // $F works anywhere
}

TEST(FramePattern, TwoFieldsAreAUsageErrorNamingBoth) {
    try {
        FramePattern::parse("shot.$F4/pyro.####.vdb", "input");
        FAIL() << "accepted two fields";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("'$F4' and '####'"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("input ", 0), 0u) << e.what();
    }
}

TEST(FramePattern, MatchIsTheInverseOfAtWithItsPadding) {
    const FramePattern p = FramePattern::parse("pyro.####.vdb", "x");
    EXPECT_EQ(p.match("pyro.1001.vdb"), 1001);
    EXPECT_EQ(p.match("pyro.0007.vdb"), 7);
    EXPECT_EQ(p.match("pyro.12345.vdb"), 12345);
    EXPECT_EQ(p.match("pyro.007.vdb"), -1);    // under-padded: another pattern's file
    EXPECT_EQ(p.match("pyro.01001.vdb"), -1);  // over-padded
    EXPECT_EQ(p.match("pyro.10a1.vdb"), -1);
    EXPECT_EQ(p.match("pyro..vdb"), -1);
    EXPECT_EQ(p.match("pyro.1001.vdb.bak"), -1);
    EXPECT_EQ(p.match("xpyro.1001.vdb"), -1);
    EXPECT_EQ(p.match("pyro.-001.vdb"), -1);
    EXPECT_EQ(FramePattern::parse("p.$F.vdb", "x").match("p.7.vdb"), 7);
    EXPECT_EQ(FramePattern::parse("p.$F.vdb", "x").match("p.07.vdb"), -1);
}

TEST(FramePattern, FramesOnDiskAreTheMatchingFilesAscending) {
    const std::string dir = test::tempDir() + "/frames-on-disk";
    std::filesystem::create_directories(dir);
    for (const char* name : {"pyro.1003.vdb", "pyro.1001.vdb", "pyro.1010.vdb", "pyro.001.vdb", "pyro.1002.vdb.tmp",
                             "other.1004.vdb", "pyro.1005.exr"})
        std::ofstream(dir + "/" + name) << "x";
    EXPECT_EQ(FramePattern::parse(dir + "/pyro.####.vdb", "x").framesOnDisk("x"), (std::vector<int>{1001, 1003, 1010}));
    EXPECT_TRUE(FramePattern::parse(dir + "/none.####.vdb", "x").framesOnDisk("x").empty());
    EXPECT_TRUE(FramePattern::parse(dir + "/missing-folder/p.####.vdb", "x").framesOnDisk("x").empty());
    try {
        FramePattern::parse(dir + "/f####/pyro.vdb", "input").framesOnDisk("input");
        FAIL() << "scanned a field in a folder name";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("--frames"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace vdbmarch
