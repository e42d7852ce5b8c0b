/// @file SubmitScripts_test.cpp
/// `submit` writes its array scripts like every other output (issue #23: the same class of
/// fault as item 2 beyond the images): through a hidden temporary, so a FIFO left at a
/// script's name is replaced rather than opened (which would block), and a file-size
/// limit is exit 4 with no partial script under the real name.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

namespace fs = std::filesystem;

TEST(SubmitScripts, AFifoAtAScriptsNameIsReplacedNotOpened) {
    test::GuardBox box;
    fs::create_directories(box.dir.file("job/logs"));
    ASSERT_EQ(::mkfifo(box.dir.file("job/render.sbatch").c_str(), 0644), 0);
    const test::CliRun r =
        test::runIn(box.dir.path(), "submit --dry-run --job-dir job -- " + box.render("-o o.exr"), 65536, 20);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_LT(r.seconds, 10);
    const std::string script = box.dir.file("job/render.sbatch");
    ASSERT_TRUE(fs::is_regular_file(script));
    EXPECT_EQ(test::readFile(script, 4096).rfind("#!/bin/sh\n", 0), 0u);
    EXPECT_TRUE(fs::status(script).permissions() == (fs::perms::owner_all | fs::perms::group_read |
                                                      fs::perms::group_exec | fs::perms::others_read |
                                                      fs::perms::others_exec));
    EXPECT_TRUE(test::filesContaining(box.dir.file("job"), ".vdbmarch-").empty());
}

TEST(SubmitScripts, AFileSizeLimitIsExit4AndLeavesNoScript) {
    test::GuardBox box;
    // 400 tasks of some 250 bytes each: a script of about 100 KiB, over a 16 KiB limit.
    const test::CliRun r = test::runIn(
        box.dir.path(), "submit --dry-run --frames 1-400 --job-dir job -- " + box.render("-o o.####.exr"), 16, 20);
    EXPECT_TRUE(test::refusedWith(r, 4, {"render.sbatch"})) << r.err;
    EXPECT_FALSE(fs::exists(box.dir.file("job/render.sbatch")));
    EXPECT_TRUE(test::filesContaining(box.dir.file("job"), ".vdbmarch-").empty());
}

}  // namespace
}  // namespace vdbmarch
