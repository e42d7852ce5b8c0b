// An install that travels: `cmake --install` into a fresh prefix, the prefix moved, and
// the moved copy renders with its preview; nothing of the build or source tree is needed.
#include <gtest/gtest.h>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;
using test::shell;

TEST(Install, AMovedPrefixRendersWithItsOwnColourConfig) {
    test::CliScratch dir;
    std::string log;
    ASSERT_EQ(shell("cmake --install " + q(VDBMARCH_BUILD_DIR) + " --prefix " + q(dir.file("prefix")), &log), 0) << log;
    ASSERT_EQ(std::rename(dir.file("prefix").c_str(), dir.file("moved").c_str()), 0);
    const std::string bin = dir.file("moved/bin/vdbmarch");
    ASSERT_TRUE(std::filesystem::exists(dir.file("moved/share/vdbmarch/ocio/config.ocio")));
    ASSERT_TRUE(std::filesystem::exists(dir.file("moved/share/doc/vdbmarch/pipeline.md")));
    // No data path of the source or build tree is compiled in (a sanitizer build keeps
    // source file names for its reports, so only the data folders are looked for).
    const std::string binary = test::readFile(bin);
    EXPECT_EQ(binary.find(VDBMARCH_SOURCE_DIR "/data"), std::string::npos);
    EXPECT_EQ(binary.find(VDBMARCH_BUILD_DIR "/share"), std::string::npos);
    EXPECT_EQ(binary.find("ocio/config.ocio"), binary.find("share/vdbmarch/ocio/config.ocio") + 15)
        << "the only config path is the relative one";

    test::writeMovingBlob(dir.file("b.vdb"), 1);
    // From another folder, with $OCIO unset: the config is found beside the executable.
    const std::string run = "cd / && env -u OCIO " + q(bin) + " ";
    ASSERT_EQ(shell(run + "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --preview " +
                     q(dir.file("o.png")) + " --res 48x27 -v",
                 &log),
              0)
        << log;
    EXPECT_TRUE(std::filesystem::exists(dir.file("o.png")));
    ASSERT_EQ(shell(run + "render --list-displays", &log), 0) << log;
    EXPECT_TRUE(contains(log, "OCIO config " + dir.file("moved/share/vdbmarch/ocio/config.ocio"))) << log;
    EXPECT_TRUE(contains(log, "display 'sRGB' (default)")) << log;
    EXPECT_TRUE(contains(log, "  view 'Standard' (default)")) << log;

    // With the config gone, a preview fails with one line that says what to do.
    std::filesystem::remove(dir.file("moved/share/vdbmarch/ocio/config.ocio"));
    EXPECT_EQ(shell(run + "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("p.exr")) + " --preview " +
                     q(dir.file("p.png")),
                 &log),
              1);
    EXPECT_TRUE(contains(log, "set $OCIO or --ocio")) << log;
    EXPECT_FALSE(std::filesystem::exists(dir.file("p.exr")));
}

TEST(Install, DisplayAndViewAreChosenByNameAndCheckedAgainstTheConfig) {
    test::CliScratch dir;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string base = "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --res 48x27 ";
    std::string err;
    ASSERT_EQ(test::runCli(base + "--preview " + q(dir.file("std.png")), nullptr, &err), 0) << err;
    ASSERT_EQ(test::runCli(base + "--preview " + q(dir.file("raw.png")) + " --view Raw", nullptr, &err), 0) << err;
    EXPECT_NE(test::readFile(dir.file("std.png")), test::readFile(dir.file("raw.png")));
    ASSERT_EQ(test::runCli(base + "--preview " + q(dir.file("aces.png")) + " --view 'ACES 1.0 SDR-video' --exposure 1",
                           nullptr, &err),
              0)
        << err;
    EXPECT_NE(test::readFile(dir.file("std.png")), test::readFile(dir.file("aces.png")));
    EXPECT_EQ(test::runCli(base + "--preview " + q(dir.file("x.png")) + " --display Cinema", nullptr, &err), 2);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "no such display; it has 'sRGB'")) << err;
    EXPECT_EQ(test::runCli(base + "--preview " + q(dir.file("x.png")) + " --view Filmic", nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "no such view; it has 'Standard', 'ACES 1.0 SDR-video', 'Raw'")) << err;
    EXPECT_EQ(test::runCli(base + "--view Filmic", nullptr, &err), 2) << "checked without a preview too";
    EXPECT_EQ(test::runCli(base + "--preview " + q(dir.file("x.png")) + " --ocio " + q(dir.file("none.ocio")), nullptr,
                           &err),
              2);
    EXPECT_TRUE(contains(err, "cannot load OCIO config")) << err;
    // --ocio beats $OCIO.
    EXPECT_EQ(test::runGuarded(base + "--preview " + q(dir.file("o2.png")) + " --ocio " +
                                   q(VDBMARCH_DEFAULT_OCIO_CONFIG),
                               60, 8388608, "OCIO=" + dir.file("broken.ocio"))
                  .code,
              0);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

}  // namespace
}  // namespace vdbmarch
