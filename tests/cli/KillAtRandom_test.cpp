/// @file KillAtRandom_test.cpp
/// SIGKILL cannot be caught, so only the write-temporary, fsync, rename design keeps the
/// targets whole: the real binary is killed 50 times at seeded random moments covering
/// start-up, loading, rendering and writing, with an old target or none, and each target
/// must then be absent, the old bytes, or a complete image that reads back fully.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

extern char** environ;

namespace {

using namespace vdbmarch;
namespace fs = std::filesystem;

/// Starts the binary with `args`, its output thrown away; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    std::string binary = VDBMARCH_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? pid : -1;
}

/// Whether `path` is an image OIIO opens and reads completely, of the expected size.
bool completeImage(const std::string& path, int width, int height) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return false;
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width != width || spec.height != height) return false;
    std::vector<float> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
    in->close();
    return ok;
}

TEST(KillAtRandom, TargetsAreNeverPartial) {
    openvdb::initialize();
    test::CliScratch dir;
    const std::string vdb = dir.file("box.vdb");
    {
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(7), 1.0f)});
    }
    const std::string exr = dir.file("out.exr"), png = dir.file("out.png");
    const int w = 400, h = 300;
    const std::vector<std::string> args = {"render", vdb, "-o", exr, "--preview", png, "--res", "400x300",
                                           "--compression", "zip"};

    // One run to the end: how long a whole render takes here, and that it succeeds.
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t first = spawn(args);
    ASSERT_GT(first, 0);
    int status = 0;
    ASSERT_EQ(::waitpid(first, &status, 0), first);
    const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
    ASSERT_TRUE(completeImage(exr, w, h));
    ASSERT_TRUE(completeImage(png, w, h));

    std::mt19937 rng(20240605);  // fixed seed: the same moments every run
    // Half the kills anywhere in the run, half in its last 40 %, where rendering ends and
    // the outputs are written and renamed.
    // The first run may have been quicker than later ones on a loaded machine (a parallel
    // ctest), so a late kill that replaced nothing stretches the estimate of a whole run.
    double estimate = full;
    using Range = std::uniform_real_distribution<double>;
    Range anywhere, late;
    const std::string oldExr = "old EXR bytes, not an image", oldPng = "old PNG bytes";
    int killed = 0, finished = 0, replaced = 0;
    const auto budget = std::chrono::steady_clock::now() + std::chrono::seconds(90);
    for (int i = 0; i < 50 && std::chrono::steady_clock::now() < budget; ++i) {
        SCOPED_TRACE("run " + std::to_string(i));
        const bool hadOld = i % 2 == 0;
        std::error_code ec;
        fs::remove(exr, ec);
        fs::remove(png, ec);
        if (hadOld) {
            test::writeFile(exr, oldExr);
            test::writeFile(png, oldPng);
        }
        const bool lateKill = i % 4 >= 2;
        const double delay = lateKill ? late(rng, Range::param_type(0.6 * estimate, 1.1 * estimate))
                                      : anywhere(rng, Range::param_type(0.0, 1.2 * estimate));
        const pid_t pid = spawn(args);
        ASSERT_GT(pid, 0);
        std::this_thread::sleep_for(std::chrono::duration<double>(delay));
        ::kill(pid, SIGKILL);
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        if (WIFSIGNALED(status)) ++killed;
        else ++finished;

        for (const auto& [path, old] : {std::pair{exr, oldExr}, std::pair{png, oldPng}}) {
            if (!fs::exists(path)) {
                // The old file is hard-linked aside before the rename, so it never vanishes.
                EXPECT_FALSE(hadOld) << path << ": the old file vanished after a kill at " << delay << " s";
                continue;
            }
            const std::string bytes = test::readFile(path);
            if (hadOld && bytes == old) continue;
            EXPECT_TRUE(completeImage(path, w, h)) << path << " is neither the old file nor a whole image ("
                                                   << bytes.size() << " bytes) after a kill at " << delay << " s";
            ++replaced;
        }
        if (lateKill && replaced == 0) estimate *= 1.25;
        // What SIGKILL leaves is hidden litter beside the targets, never the targets.
        for (const auto& f : test::filesContaining(dir.path(), ".vdbmarch-")) fs::remove(f, ec);
    }
    EXPECT_GE(killed + finished, 40) << "the 90 s budget cut the loop short";
    EXPECT_GE(killed, 10) << "too few runs were interrupted to test anything";
    EXPECT_GE(replaced, 1) << "no run got as far as replacing a target (the first run took " << full
                           << " s, the last estimate of a whole run was " << estimate << " s)";
}

}  // namespace
