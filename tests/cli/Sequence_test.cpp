// Frame sequences through the real binary: patterns, gaps, failures that do not stop the
// run, --fail-fast, --skip-existing after a SIGKILL, the camera that does not jump.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// Frames `frames` of the moving blob as dir/blob.NNNN.vdb.
struct Sequence {
    test::CliScratch dir;
    explicit Sequence(const std::vector<int>& frames) {
        for (int f : frames) test::writeMovingBlob(vdb(f), f);
    }
    std::string vdb(int f) const { return dir.file(fmt(f, "blob", ".vdb")); }
    std::string exr(int f) const { return dir.file(fmt(f, "out", ".exr")); }
    static std::string fmt(int f, const char* stem, const char* ext) {
        char b[64];
        std::snprintf(b, sizeof b, "%s.%04d%s", stem, f, ext);
        return b;
    }
    std::string pattern() const { return q(dir.file("blob.####.vdb")); }
    std::string outPattern() const { return q(dir.file("out.$F4.exr")); }
};

nlohmann::json headerScene(const std::string& exr) { return nlohmann::json::parse(test::readRawExr(exr).scene); }

TEST(Sequence, RendersTheFramesOnDiskAndReportsTheGaps) {
    Sequence s({1, 2, 4, 7});
    std::string out, err;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27", &out, &err), 0) << err;
    EXPECT_TRUE(contains(err, "frames 1-2, 4, 7 found, 3, 5-6 missing")) << err;
    EXPECT_TRUE(contains(err, "4 frames: 4 rendered")) << err;
    EXPECT_TRUE(contains(err, "frame 2 [2/4]: rendered ")) << err;
    EXPECT_TRUE(contains(err, "; sequence 50%, ")) << err;
    EXPECT_TRUE(contains(err, "[4/4]: rendered ")) << err;
    for (int f : {1, 2, 4, 7}) {
        const nlohmann::json scene = headerScene(s.exr(f));
        EXPECT_EQ(scene["vdb"], s.vdb(f)) << "each header names its own frame's file";
        EXPECT_FALSE(scene.contains("frames")) << "a frame replays as a still";
    }
    EXPECT_TRUE(out.empty()) << out;
}

TEST(Sequence, AFrameEqualsTheStillRenderOfItsFileAndItsHeaderReplaysIt) {
    Sequence s({1, 2});
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --framing each"), 0);
    const std::string still = s.dir.file("still.exr"), replay = s.dir.file("replay.exr");
    ASSERT_EQ(test::runCli("render " + q(s.vdb(2)) + " -o " + q(still) + " --res 48x27"), 0);
    EXPECT_EQ(test::readRawExr(s.exr(2)).pixels, test::readRawExr(still).pixels);
    test::writeFile(s.dir.file("frame2.json"), test::readRawExr(s.exr(2)).scene);
    ASSERT_EQ(test::runCli("render --scene " + q(s.dir.file("frame2.json")) + " -o " + q(replay)), 0);
    EXPECT_EQ(test::readRawExr(replay).pixels, test::readRawExr(still).pixels);
}

TEST(Sequence, TheDefaultCameraFramesTheFirstFrameAndStays) {
    Sequence s({1, 2, 3});
    std::string err;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27", nullptr, &err), 0);
    EXPECT_TRUE(contains(err, "camera framed on frame 1's medium")) << err;
    const auto first = headerScene(s.exr(1))["camera"];
    for (int f : {2, 3}) {
        EXPECT_EQ(headerScene(s.exr(f))["camera"]["eye"], first["eye"]) << f;
        EXPECT_EQ(headerScene(s.exr(f))["camera"]["lookat"], first["lookat"]) << f;
    }
    // --framing each follows the medium, which moves and grows.
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --framing each"), 0);
    EXPECT_NE(headerScene(s.exr(3))["camera"]["eye"], first["eye"]);
    EXPECT_EQ(headerScene(s.exr(1))["camera"]["eye"], first["eye"]);
}

TEST(Sequence, FramingOnANamedFrameGivesEveryChunkTheSameCamera) {
    // Two "farm tasks" of one sequence, each with its own chunk, frame alike.
    Sequence s({1, 2, 3, 4});
    test::CliScratch one;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + q(one.file("o.####.exr")) + " --res 48x27"), 0);
    std::string err;
    for (const char* chunk : {"1-2", "3-4"})
        ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --framing 1 --frames " +
                                   chunk,
                               nullptr, &err),
                  0)
            << err;
    EXPECT_TRUE(contains(err, "camera framed on frame 1's medium (--framing 1)")) << err;
    for (int f = 1; f <= 4; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "o.%04d.exr", f);
        EXPECT_EQ(test::readRawExr(s.exr(f)).pixels, test::readRawExr(one.file(name)).pixels) << "frame " << f;
    }
    EXPECT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --framing 9 --frames 1",
                           nullptr, &err),
              3);
    EXPECT_TRUE(contains(err, "blob.0009.vdb")) << err;
}

/// Frame `f` of the sequence as a file whose density grid is empty (a simulation's start).
void writeEmptyFrame(const std::string& path) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create();
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    openvdb::io::File(path).write({grid});
}

TEST(Sequence, EmptyFirstFramesRenderAsTheBackgroundAndTheFirstMediumFramesTheRest) {
    // model.md §1 rev 3: exit 0, each empty frame the background with a warning, and the
    // camera of the first non-empty frame kept — also on resume and with --framing N.
    Sequence s({3, 4});
    writeEmptyFrame(s.vdb(1));
    writeEmptyFrame(s.vdb(2));
    std::string err;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27", nullptr, &err), 0) << err;
    EXPECT_TRUE(contains(err, "4 frames: 4 rendered")) << err;
    EXPECT_TRUE(contains(err, "grid 'density' is empty")) << err;
    EXPECT_TRUE(contains(err, "camera framed on frame 3's medium")) << err;
    const auto third = headerScene(s.exr(3))["camera"];
    EXPECT_EQ(headerScene(s.exr(4))["camera"]["eye"], third["eye"]);
    for (int f : {1, 2}) {
        const test::RawExr e = test::readRawExr(s.exr(f));
        ASSERT_TRUE(e.ok) << f;
        EXPECT_TRUE(std::all_of(e.pixels.begin(), e.pixels.end(), [](unsigned char b) { return b == 0; })) << f;
    }
    // A still of frame 3 frames alike: the sequence's camera is frame 3's own default.
    const std::string still = s.dir.file("still.exr");
    ASSERT_EQ(test::runCli("render " + q(s.vdb(3)) + " -o " + q(still) + " --res 48x27"), 0);
    EXPECT_EQ(test::readRawExr(s.exr(4)).scene.empty(), false);
    EXPECT_EQ(headerScene(still)["camera"]["eye"], third["eye"]);
    // Resumed: the finished empty frames are skipped and do not frame the rest.
    std::filesystem::remove(s.exr(3));
    std::filesystem::remove(s.exr(4));
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --skip-existing", nullptr,
                           &err),
              0)
        << err;
    EXPECT_EQ(headerScene(s.exr(4))["camera"]["eye"], third["eye"]) << err;
    // A farm task framing on an empty frame frames on the first later frame with a medium.
    test::CliScratch task;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + q(task.file("o.####.exr")) +
                               " --res 48x27 --framing 1 --frames 4",
                           nullptr, &err),
              0)
        << err;
    EXPECT_TRUE(contains(err, "camera framed on frame 3's medium (--framing 1, whose grid is empty)")) << err;
    EXPECT_EQ(test::readRawExr(task.file("o.0004.exr")).pixels, test::readRawExr(s.exr(4)).pixels);
}

TEST(Sequence, AMissingOrCorruptFrameFailsAloneAndSetsTheExitCode) {
    Sequence s({1, 2, 4});
    test::writeFile(s.vdb(2), "not a vdb file at all");
    std::string err;
    const std::string cmd = "render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27 --frames 1-4";
    EXPECT_EQ(test::runCli(cmd, nullptr, &err), 3) << err;
    EXPECT_TRUE(contains(err, "error: frame 2 [2/4]:")) << err;
    EXPECT_TRUE(contains(err, "error: frame 3 [3/4]:")) << err;
    EXPECT_TRUE(contains(err, "error: 4 frames: 2 rendered, 2 failed (2-3)")) << err;
    EXPECT_TRUE(std::filesystem::exists(s.exr(1)));
    EXPECT_TRUE(std::filesystem::exists(s.exr(4))) << "the run goes on after a failed frame";
    EXPECT_TRUE(test::filesContaining(s.dir.path(), ".vdbmarch-tmp").empty());

    std::filesystem::remove(s.exr(4));
    EXPECT_EQ(test::runCli(cmd + " --fail-fast", nullptr, &err), 3);
    EXPECT_TRUE(contains(err, "2 not attempted (--fail-fast)")) << err;
    EXPECT_FALSE(std::filesystem::exists(s.exr(4)));
}

TEST(Sequence, PatternMistakesAreUsageErrorsBeforeAnyFrame) {
    Sequence s({1, 2});
    struct Case {
        std::string args;
        int code;
        std::string says;
    };
    const std::string res = " --res 48x27";
    const std::vector<Case> cases = {
        {"render " + s.pattern() + " -o " + q(s.dir.file("one.exr")) + res, 2, "need a frame field in the output"},
        {"render " + s.pattern() + " -o " + s.outPattern() + " --preview " + q(s.dir.file("p.png")) + res, 2,
         "frame field in the preview"},
        {"render " + q(s.dir.file("none.####.vdb")) + " -o " + s.outPattern() + res, 3, "no file matches"},
        {"render " + q(s.vdb(1)) + " -o " + s.outPattern() + res, 2, "give --frames"},
        {"render " + q(s.dir.file("a.####.$F4.vdb")) + " -o " + s.outPattern() + res, 2, "more than one frame field"},
        {"render " + s.pattern() + " -o " + s.outPattern() + " --frames 3-1" + res, 2, "--frames '3-1'"},
        {"render " + s.pattern() + " -o " + s.outPattern() + " --framing sometimes" + res, 2, "first, each or a frame number"},
        {"render " + s.pattern() + " -o " + q(s.dir.file("out.####.png")) + res, 2, ".exr"},
    };
    for (const Case& c : cases) {
        std::string err;
        EXPECT_EQ(test::runCli(c.args, nullptr, &err), c.code) << c.args << "\n" << err;
        EXPECT_TRUE(test::isOneErrorLine(err)) << c.args;
        EXPECT_TRUE(contains(err, c.says)) << err;
    }
    EXPECT_TRUE(test::leftNothingIn(s.dir.path()));
}

TEST(Sequence, AFileNamedWithFieldCharactersIsStillAStill) {
    test::CliScratch dir;
    std::filesystem::create_directories(dir.file("take#2"));
    test::writeMovingBlob(dir.file("take#2/smoke#1.vdb"), 1);
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(dir.file("take#2/smoke#1.vdb")) + " -o " + q(dir.file("take#2/o.exr")) +
                               " --res 32x18",
                           nullptr, &err),
              0)
        << err;
    EXPECT_TRUE(err.empty()) << "a still says nothing: " << err;
    EXPECT_TRUE(std::filesystem::exists(dir.file("take#2/o.exr")));
}

TEST(Sequence, SkipExistingDoesNotTakeACropForTheFrame) {
    Sequence s({1});
    const std::string args = "render " + q(s.vdb(1)) + " -o " + q(s.exr(1)) + " --res 48x27";
    ASSERT_EQ(test::runCli(args + " --crop 0,0,8,8"), 0);
    std::string err;
    ASSERT_EQ(test::runCli(args + " --skip-existing -v", nullptr, &err), 0) << err;
    EXPECT_FALSE(contains(err, "skipped")) << err;
    EXPECT_EQ(test::readRawExr(s.exr(1)).width, 48) << "the crop was taken for the whole frame";
    ASSERT_EQ(test::runCli(args + " --skip-existing -v", nullptr, &err), 0) << err;
    EXPECT_TRUE(contains(err, "skipped (--skip-existing)")) << err;
    EXPECT_EQ(test::runCli(args + " --skip-existing --g 2", nullptr, &err), 2) << "flags are checked first";
}

TEST(Sequence, TheSceneFileNamesThePatternAndTheFrames) {
    Sequence s({1, 2, 3});
    test::writeFile(s.dir.file("shot.json"),
                    R"({"vdb": "blob.$F4.vdb", "frames": "1-3x2", "camera": {"width": 48, "height": 27}})");
    std::string err;
    ASSERT_EQ(test::runCli("render --scene " + q(s.dir.file("shot.json")) + " -o " + s.outPattern(), nullptr, &err), 0)
        << err;
    EXPECT_TRUE(std::filesystem::exists(s.exr(1)) && std::filesystem::exists(s.exr(3)));
    EXPECT_FALSE(std::filesystem::exists(s.exr(2)));
    EXPECT_EQ(headerScene(s.exr(3))["vdb"], s.vdb(3));
    // --frames overrides the scene's.
    ASSERT_EQ(test::runCli("render --scene " + q(s.dir.file("shot.json")) + " -o " + s.outPattern() + " --frames 2"), 0);
    EXPECT_TRUE(std::filesystem::exists(s.exr(2)));
    test::writeFile(s.dir.file("bad.json"), R"({"vdb": "blob.$F4.vdb", "frames": "1-x"})");
    EXPECT_EQ(test::runCli("render --scene " + q(s.dir.file("bad.json")) + " -o " + s.outPattern(), nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "bad.json: frames '1-x'")) << err;
}

/// Starts the binary in the background; returns its pid.
pid_t spawnCli(const std::string& args) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        const std::string cmd = "exec " + q(VDBMARCH_BINARY) + " " + args + " >/dev/null 2>&1";
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    return pid;
}

struct stat statOf(const std::string& path) {
    struct stat st {};
    ::stat(path.c_str(), &st);
    return st;
}

TEST(Sequence, SkipExistingResumesASequenceKilledMidFrame) {
    const std::vector<int> frames = {1, 2, 3, 4, 5, 6};
    Sequence s(frames);
    const std::string args = "render " + s.pattern() + " -o " + s.outPattern() + " --res 200x112 --spp 4 --threads 1";
    // The reference: a clean run elsewhere.
    test::CliScratch ref;
    ASSERT_EQ(test::runCli("render " + s.pattern() + " -o " + q(ref.file("ref.####.exr")) +
                           " --res 200x112 --spp 4"),
              0);

    const pid_t pid = spawnCli(args);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!std::filesystem::exists(s.exr(2)) && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the render ended before it was killed; make it slower";
    ASSERT_TRUE(std::filesystem::exists(s.exr(2)));
    ASSERT_FALSE(std::filesystem::exists(s.exr(6)));
    for (int f : frames)  // every file present is a whole frame
        if (std::filesystem::exists(s.exr(f))) {
            EXPECT_TRUE(test::readRawExr(s.exr(f)).ok) << f;
        }
    const struct stat before = statOf(s.exr(1));

    std::string err;
    ASSERT_EQ(test::runCli(args + " --skip-existing", nullptr, &err), 0) << err;
    EXPECT_TRUE(contains(err, "frame 1 [1/6]: skipped, complete")) << err;
    EXPECT_TRUE(contains(err, "(from its EXR)")) << "the resumed run frames as the killed one did: " << err;
    const struct stat after = statOf(s.exr(1));
    EXPECT_EQ(before.st_ino, after.st_ino);
    EXPECT_EQ(before.st_mtim.tv_nsec, after.st_mtim.tv_nsec);
    for (int f : frames) {
        char name[32];
        std::snprintf(name, sizeof name, "ref.%04d.exr", f);
        EXPECT_EQ(test::readRawExr(s.exr(f)).pixels, test::readRawExr(ref.file(name)).pixels) << "frame " << f;
    }
    EXPECT_TRUE(test::filesContaining(s.dir.path(), ".vdbmarch-tmp").empty());
}

TEST(Sequence, SkipExistingRerendersAFrameCutShort) {
    Sequence s({1, 2});
    const std::string args = "render " + s.pattern() + " -o " + s.outPattern() + " --res 48x27";
    ASSERT_EQ(test::runCli(args), 0);
    const std::string whole = test::readFile(s.exr(2));
    test::writeFile(s.exr(2), whole.substr(0, whole.size() / 2));
    std::string err;
    ASSERT_EQ(test::runCli(args + " --skip-existing", nullptr, &err), 0) << err;
    EXPECT_TRUE(contains(err, "frame 2 [2/2]: rendered")) << err;
    EXPECT_EQ(test::readFile(s.exr(2)).size(), whole.size());
}

}  // namespace
}  // namespace vdbmarch
