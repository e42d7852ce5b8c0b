/// @file FileGuard_test.cpp
/// Every file the pipeline opens or inspects besides the .vdb goes through one guard
/// (io/GuardedFile.h): a FIFO without a writer or a device put where a merge tile, an
/// existing target of --skip-existing, an OCIO config or a log file belongs is refused at
/// once with one line and its exit code, never waited on; a log that loses lines fails
/// the run; a scene file is read whole, NUL bytes included; long paths are shortened.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "vdbmarch/core/openvdb/Grids.h"

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::contains;
using test::q;
namespace fs = std::filesystem;

struct Scratch {
    test::CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    std::string fifo = dir.file("pipe.fifo");
    Scratch() {
        openvdb::initialize();
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(5), 1.0f)});
        f.close();
        EXPECT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    }
    std::string render(const std::string& extra, const std::string& out = "out.exr") const {
        return "render " + q(vdb) + " -o " + q(dir.file(out)) + " --res 16x12 " + extra;
    }
};

::testing::AssertionResult refusedAtOnce(const CliRun& r, int code, const std::string& says) {
    if (r.code != code) return ::testing::AssertionFailure() << "exit " << r.code << ", expected " << code << ": " << r.err;
    if (auto one = test::isOneErrorLine(r.err); !one) return one;
    if (!contains(r.err, says)) return ::testing::AssertionFailure() << "no '" << says << "' in: " << r.err;
    if (r.seconds > 5) return ::testing::AssertionFailure() << "took " << r.seconds << " s";
    return ::testing::AssertionSuccess();
}

TEST(FileGuard, AFifoOrADeviceAsAMergeTileIsRefused) {
    Scratch s;
    ASSERT_EQ(test::runGuarded(s.render("--tile 0/2", "t0.exr"), 60).code, 0);
    for (const std::string& bad : {s.fifo, std::string("/dev/zero"), s.dir.path()}) {
        const CliRun r = test::runGuarded("merge " + q(s.dir.file("t0.exr")) + " " + q(bad) + " -o " +
                                              q(s.dir.file("m.exr")),
                                          20);
        EXPECT_TRUE(refusedAtOnce(r, 3, "not a regular file")) << bad;
        EXPECT_TRUE(contains(r.err, bad)) << r.err;
    }
    EXPECT_FALSE(fs::exists(s.dir.file("m.exr")));
}

TEST(FileGuard, AFifoAsTheExistingTargetIsNotCompleteAndIsReplaced) {
    Scratch s;
    const std::string target = s.dir.file("f.exr");
    ASSERT_EQ(::mkfifo(target.c_str(), 0600), 0);
    const CliRun r = test::runGuarded(s.render("--skip-existing", "f.exr"), 30);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_LT(r.seconds, 20);
    EXPECT_TRUE(fs::is_regular_file(target));
    // And now it is complete: skipped.
    const CliRun again = test::runGuarded(s.render("--skip-existing -v", "f.exr"), 30);
    EXPECT_EQ(again.code, 0) << again.err;
    EXPECT_TRUE(contains(again.err, "skipped")) << again.err;
}

TEST(FileGuard, AFifoOrADeviceAsTheColourConfigIsAUsageError) {
    Scratch s;
    for (const std::string& bad : {s.fifo, std::string("/dev/zero")}) {
        EXPECT_TRUE(refusedAtOnce(test::runGuarded(s.render("--preview " + q(s.dir.file("p.png")) + " --ocio " + q(bad)), 20),
                                  2, "--ocio: OCIO config"))
            << bad;
        // $OCIO is the user's setting too: the same exit code, naming it.
        EXPECT_TRUE(refusedAtOnce(test::runGuarded(s.render("--preview " + q(s.dir.file("p.png"))), 20, 8388608,
                                                   "OCIO=" + q(bad)),
                                  2, "$OCIO: OCIO config"))
            << bad;
    }
    EXPECT_TRUE(test::leftNothingIn(s.dir.path()));
}

TEST(FileGuard, ALogFileThatIsAFifoOrADeviceIsAnOutputErrorInPlainText) {
    Scratch s;
    for (const std::string& bad : {s.fifo, std::string("/dev/full"), std::string("/dev/zero"), s.dir.path()}) {
        for (const char* format : {"text", "json"}) {
            const CliRun r = test::runGuarded(s.render(std::string("--log-format ") + format + " --log-file " + q(bad)), 20);
            EXPECT_TRUE(refusedAtOnce(r, 4, "not a regular file")) << bad << " " << format;
            EXPECT_TRUE(contains(r.err, "--log-file: ")) << r.err;
            EXPECT_EQ(r.err.rfind("vdbmarch: error: ", 0), 0u) << "a plain line even for a JSON log: " << r.err;
        }
    }
    EXPECT_FALSE(fs::exists(s.dir.file("out.exr")));
}

TEST(FileGuard, ALogThatLosesLinesFailsTheRun) {
    Scratch s;
    // A log already at the file-size limit: every append fails with EFBIG (SIGXFSZ is
    // ignored, as a batch shell may do), while the small EXR still fits.
    const std::string log = s.dir.file("full.log");
    test::writeFile(log, std::string(64 * 1024, 'x'));
    std::string out;
    const int code = test::shell("ulimit -f 128; trap '' XFSZ; " + q(VDBMARCH_BINARY) + " " +
                                     s.render("-v --log-file " + q(log)) + " 2>&1",
                                 &out);
    EXPECT_EQ(code, 4) << out;
    EXPECT_TRUE(contains(out, "the log could not be written in full")) << out;
    EXPECT_TRUE(contains(out, "full.log")) << out;
}

TEST(FileGuard, ASceneFileIsReadWholeNulBytesIncluded) {
    Scratch s;
    const std::string scene = s.dir.file("nul.json");
    test::writeFile(scene, std::string("{\"render\": {\"spp\": 1}}\0{\"broken", 33));
    const CliRun r = test::runGuarded(s.render("--scene " + q(scene)), 20);
    EXPECT_TRUE(refusedAtOnce(r, 2, "a NUL byte at offset 22")) << r.err;
}

TEST(FileGuard, LongPathsAreShortenedInTheErrorLine) {
    Scratch s;
    const std::string longDir = std::string(3000, 'd');
    const CliRun r = test::runGuarded("merge " + q(s.dir.file(longDir + "/t.exr")) + " -o " + q(s.dir.file("m.exr")), 20);
    EXPECT_EQ(r.code, 3) << r.err.substr(0, 400);
    EXPECT_TRUE(test::isOneErrorLine(r.err));
    EXPECT_LT(r.err.size(), 600u) << r.err.size();
    EXPECT_TRUE(contains(r.err, "bytes ...]")) << r.err;
}

}  // namespace
}  // namespace vdbmarch
