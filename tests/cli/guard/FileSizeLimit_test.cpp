/// @file FileSizeLimit_test.cpp
/// A batch job's file-size limit (`ulimit -f`, RLIMIT_FSIZE) with SIGXFSZ at its default
/// action, which kills a process whose write passes the limit (issue #23 item 2): every
/// output that outgrows it (the EXR, the deep file, the log, a merge) is exit 4 with one
/// line naming the user's path, no hidden temporary left, and the old file kept.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
namespace fs = std::filesystem;

/// Exit 4 (not death by signal 25), naming the target and the cause, and nothing but the
/// files `kept` (and the input) left in the folder.
::testing::AssertionResult refusedForSize(const CliRun& r, const std::string& dir, const std::string& target,
                                          const std::vector<std::string>& kept) {
    if (r.code != 4) return ::testing::AssertionFailure() << "exit " << r.code << " (153 = SIGXFSZ): " << r.err;
    if (!test::contains(r.err, target) || !test::contains(r.err, "File too large"))
        return ::testing::AssertionFailure() << "does not name '" << target << "' and the limit: " << r.err;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name == "box.vdb" || std::find(kept.begin(), kept.end(), name) != kept.end()) continue;
        return ::testing::AssertionFailure() << "left " << name;
    }
    return ::testing::AssertionSuccess();
}

TEST(FileSizeLimit, AnImageOverTheLimitIsExit4AndLeavesTheOldOne) {
    test::GuardBox box;
    ASSERT_EQ(test::runIn(box.dir.path(), box.render("-o o.exr")).code, 0);
    const std::string old = test::readFile(box.dir.file("o.exr"));
    // 640x480 float RGBA is some 100 KiB compressed: over a 16 KiB limit.
    const CliRun r = test::runIn(box.dir.path(), box.render("-o o.exr --compression none", "640x480"), 16);
    EXPECT_TRUE(test::isOneErrorLine(r.err)) << r.err;
    EXPECT_TRUE(refusedForSize(r, box.dir.path(), "'o.exr'", {"o.exr"}));
    EXPECT_EQ(test::readFile(box.dir.file("o.exr")), old);
}

TEST(FileSizeLimit, ADeepFileOverTheLimitTakesTheImageWithIt) {
    test::GuardBox box;
    // The flat EXR fits in 64 KiB, the deep one (a sample every few steps) does not.
    const CliRun r = test::runIn(box.dir.path(), box.render("-o o.exr --half --deep d.exr --deep-opacity 0.001",
                                                            "160x120"),
                                 64);
    EXPECT_TRUE(test::isOneErrorLine(r.err)) << r.err;
    EXPECT_TRUE(refusedForSize(r, box.dir.path(), "'d.exr'", {}));
}

TEST(FileSizeLimit, ALogOverTheLimitIsExit4) {
    test::GuardBox box;
    // A sequence's log outgrows 1 KiB long before its small frames do.
    const CliRun r = test::runIn(box.dir.path(),
                                 box.render("-o 'o.####.exr' --frames 1-40 --log-file log.txt -v --compression zips",
                                            "8x8"),
                                 1);
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_TRUE(test::contains(r.err, "--log-file") && test::contains(r.err, "could not be written in full")) << r.err;
    for (const auto& e : fs::directory_iterator(box.dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".vdbmarch-"), std::string::npos) << e.path();
}

TEST(FileSizeLimit, AMergeOverTheLimitIsExit4) {
    test::GuardBox box;
    for (int i = 0; i < 2; ++i)
        ASSERT_EQ(test::runIn(box.dir.path(), box.render("-o t" + std::to_string(i) + ".exr --compression none --tile " +
                                                             std::to_string(i) + "/2",
                                                         "256x128"))
                      .code,
                  0);
    const CliRun r = test::runIn(box.dir.path(), "merge t0.exr t1.exr -o m.exr", 300);
    EXPECT_TRUE(test::isOneErrorLine(r.err)) << r.err;
    EXPECT_TRUE(refusedForSize(r, box.dir.path(), "'m.exr'", {"t0.exr", "t1.exr"}));
}

// What goes to standard output counts too: `info --json > f` that f's limit cuts short is
// exit 4, not a truncated listing behind exit 0.
TEST(FileSizeLimit, StandardOutputCutShortIsExit4) {
    test::GuardBox box;
    openvdb::GridPtrVec grids;
    for (int i = 0; i < 30; ++i)
        grids.push_back(test::makeBox(openvdb::Coord(0), openvdb::Coord(3 + i % 4), 0.5f, "grid" + std::to_string(i)));
    openvdb::io::File f(box.dir.file("many.vdb"));
    f.write(grids);
    f.close();
    const CliRun full = test::runIn(box.dir.path(), "info --json many.vdb");
    ASSERT_EQ(full.code, 0) << full.err;
    ASSERT_GT(full.out.size(), 4096u);  // over the 2 KiB limit below
    const CliRun cut = test::runIn(box.dir.path(), "info --json many.vdb", 2);
    EXPECT_TRUE(test::refusedWith(cut, 4, {"cannot write the standard output"})) << cut.err;
}

}  // namespace
}  // namespace vdbmarch
