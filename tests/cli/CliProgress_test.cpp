/// @file CliProgress_test.cpp
/// Progress of a long render from outside the binary: with -v off a terminal, one line per
/// report with percent, elapsed and ETA, the last at 100%; nothing extra without -v; on a
/// terminal (a pseudo-terminal from script(1)) one line rewritten with '\r' even without
/// -v; a bad $VDBMARCH_PROGRESS_INTERVAL is a usage error. Renders are sized to take well
/// over the 0.05 s interval the tests set (about 0.5 s each in a release build).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

namespace {

using namespace vdbmarch;
using test::CliScratch;
using test::contains;
using test::q;

constexpr const char* kFast = "VDBMARCH_PROGRESS_INTERVAL=0.05";

/// A 48^3 box of density 1 and the -o target in a fresh folder.
struct Fixture {
    CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    std::string exr = dir.file("out.exr");
    Fixture() {
        openvdb::initialize();
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(47), 1.0f)});
        f.close();
    }
    std::string render(const std::string& extra, const std::string& size = "--res 640x360 --spp 2",
                       int threads = 2) const {
        // Two threads at most, so that a machine with many cores still takes long enough.
        return "render " + q(vdb) + " -o " + q(exr) + " --threads " + std::to_string(threads) + " " + size + " " +
               extra;
    }
};

struct Report {
    std::string phase;
    int percent;
    std::uint64_t done, total;
};

/// The progress lines of `err` in order, each checked for the full format.
std::vector<Report> reports(const std::string& err, const std::string& phase) {
    static const std::regex line(
        R"(^vdbmarch: (render|light cache) (\d+)% \((\d+)/(\d+) (tiles|shadow rays)\), )"
        R"(([0-9.]+ s|\d+ min \d\d s|\d+ h \d\d min) elapsed, ETA ([0-9.]+ s|\d+ min \d\d s|\d+ h \d\d min)$)");
    std::vector<Report> r;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);) {
        std::smatch m;
        if (std::regex_match(l, m, line) && m[1] == phase)
            r.push_back({m[1], std::stoi(m[2]), std::stoull(m[3]), std::stoull(m[4])});
    }
    return r;
}

void expectProgress(const std::vector<Report>& r, const std::string& err, const char* what) {
    ASSERT_GE(r.size(), 2u) << what << ": no progress line before the last:\n" << err;
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(r[i].total, r.back().total) << what << " line " << i;
        if (i > 0) {
            EXPECT_GE(r[i].done, r[i - 1].done) << what << ": line " << i << " went backwards\n" << err;
        }
        if (i + 1 < r.size()) {
            EXPECT_LT(r[i].percent, 100) << what << " line " << i;
        }
    }
    EXPECT_EQ(r.back().percent, 100) << err;
    EXPECT_EQ(r.back().done, r.back().total) << err;
}

TEST(CliProgress, VerboseReportsPercentElapsedAndEtaEndingAt100) {
    Fixture fx;
    const test::CliRun r = test::runGuarded(fx.render("-v"), 300, 8388608, kFast);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto tiles = reports(r.err, "render");
    expectProgress(tiles, r.err, "render");
    EXPECT_EQ(tiles.back().total, 40u * 23u) << "640x360 in 16x16 tiles";
    EXPECT_FALSE(contains(r.err, "\r")) << "off a terminal, no line is rewritten";
    // The figures of -v follow the last report.
    EXPECT_GT(r.err.find("rendered 640x360"), r.err.rfind("render 100%")) << r.err;
}

TEST(CliProgress, VerboseReportsTheLightCacheBuild) {
    Fixture fx;
    // The cache of this box takes about 0.1 s on one thread: report every millisecond.
    const test::CliRun r = test::runGuarded(fx.render("-v --light-cache on", "--res 64x36", 1), 300, 8388608,
                                            "VDBMARCH_PROGRESS_INTERVAL=0.001");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto cache = reports(r.err, "light cache");
    ASSERT_GE(cache.size(), 2u) << r.err;
    for (std::size_t i = 1; i < cache.size(); ++i) {
        EXPECT_GE(cache[i].done, cache[i - 1].done) << r.err;
    }
    EXPECT_EQ(cache.back().percent, 100) << r.err;
    EXPECT_TRUE(contains(r.err, "exact shadow rays; " + std::to_string(cache.back().total) + " shadow rays"))
        << "the last report's total is the rays the cache traced:\n" << r.err;
    EXPECT_LT(r.err.rfind("light cache 100%"), r.err.find("light cache (")) << r.err;
}

TEST(CliProgress, QuietWithoutVerboseOffATerminal) {
    Fixture fx;
    const test::CliRun r = test::runGuarded(fx.render(""), 300, 8388608, kFast);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << "a clean render off a terminal prints nothing without -v:\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliProgress, BadIntervalIsAUsageErrorBeforeLoading) {
    Fixture fx;
    for (const char* bad : {"abc", "0", "-2", "inf", "1e9"}) {
        // Validated whether or not progress is shown, so with and without -v.
        for (const char* verbose : {"", "-v"}) {
            const test::CliRun r =
                test::runGuarded(fx.render(verbose), 60, 8388608, std::string("VDBMARCH_PROGRESS_INTERVAL=") + q(bad));
            EXPECT_EQ(r.code, 2) << bad << " " << verbose << "\n" << r.err;
            EXPECT_TRUE(test::isOneErrorLine(r.err)) << bad;
            EXPECT_TRUE(contains(r.err, std::string("VDBMARCH_PROGRESS_INTERVAL='") + bad + "'")) << r.err;
            EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
        }
    }
    // Empty is unset: the default interval.
    const test::CliRun r = test::runGuarded(fx.render("", "--res 32x18"), 60, 8388608, "VDBMARCH_PROGRESS_INTERVAL=");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliProgress, OnATerminalOneLineIsRewrittenWithoutVerbose) {
    if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) (util-linux) not found";
    Fixture fx;
    const std::string log = fx.dir.file("tty.log");
    // script(1) runs the binary on a pseudo-terminal and copies what it wrote to stdout.
    // One phase (no light cache), so one line.
    const std::string inner =
        std::string("env ") + kFast + " " + q(VDBMARCH_BINARY) + " " + fx.render("--light-cache off");
    const std::string cmd = "timeout -k 5 300 script -qec " + q(inner) + " /dev/null </dev/null >" + q(log) + " 2>&1";
    const int status = std::system(cmd.c_str());
    const std::string out = test::readFile(log, 65536);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << out;
    // Each report starts with '\r' on the same line; the last one (100%) ends the line.
    std::size_t rewrites = 0;
    for (std::size_t at = out.find("\rvdbmarch: render "); at != std::string::npos;
         at = out.find("\rvdbmarch: render ", at + 1))
        ++rewrites;
    EXPECT_GE(rewrites, 2u) << out;
    const std::size_t last = out.rfind("\rvdbmarch: render 100% ");
    ASSERT_NE(last, std::string::npos) << out;
    const std::size_t end = out.find('\n', last);
    ASSERT_NE(end, std::string::npos) << "the last report does not end its line";
    EXPECT_EQ(out.find("vdbmarch: render", end), std::string::npos) << "a report after the last";
    EXPECT_EQ(out.find("\n"), end) << "a report started a new line before 100%:\n" << out;
    EXPECT_FALSE(contains(out, "traversal:")) << "-v lines without -v";
}

TEST(CliProgress, OnATerminalASequenceLineNamesItsFrame) {
    if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) (util-linux) not found";
    test::CliScratch dir;
    openvdb::initialize();
    for (const char* name : {"box.1.vdb", "box.2.vdb"}) {
        openvdb::io::File f(dir.file(name));
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(47), 1.0f)});
        f.close();
    }
    const std::string inner = std::string("env ") + kFast + " " + q(VDBMARCH_BINARY) + " render " +
                              q(dir.file("box.%d.vdb")) + " -o " + q(dir.file("o.%d.exr")) +  // no $: the outer shell would expand it
                              " --res 640x360 --spp 2 --threads 2 --light-cache off";
    const std::string log = dir.file("tty.log");
    const std::string cmd = "timeout -k 5 300 script -qec " + q(inner) + " /dev/null </dev/null >" + q(log) + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string out = test::readFile(log, 65536);
    EXPECT_TRUE(contains(out, "\rvdbmarch: frame 1 [1/2]: render ")) << out;
    EXPECT_TRUE(contains(out, "\rvdbmarch: frame 2 [2/2]: render 100% ")) << out;
    EXPECT_TRUE(contains(out, "vdbmarch: frame 2 [2/2]: rendered ")) << out;
}

}  // namespace
