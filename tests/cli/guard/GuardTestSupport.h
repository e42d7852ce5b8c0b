#pragma once
/// @file GuardTestSupport.h
/// What the guard tests share: a small box medium in a fresh folder, the refusal contract
/// (an exit code, one line naming the culprits, quickly) and a run under a file-size
/// limit with SIGXFSZ at its default action, as a batch job has it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/CliTestSupport.h"
#include "cli/PipelineTestSupport.h"
#include "support/TestVolumes.h"

namespace vdbmarch::test {

/// A 6³ box of density 1 in a fresh folder, and the render command over it.
struct GuardBox {
    CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    GuardBox() { writeGridFile(vdb, makeBox(openvdb::Coord(0), openvdb::Coord(5), 1.0f)); }
    /// `res` "" leaves --res out (for a test that gives it in `extra`).
    std::string render(const std::string& extra, const std::string& res = "32x24") const {
        return "render " + q(vdb) + (res.empty() ? std::string() : " --res " + res) + " " + extra;
    }
};

/// Exit `code`, exactly one error line holding every one of `needles`, within `maxSeconds`.
inline ::testing::AssertionResult refusedWith(const CliRun& r, int code, const std::vector<std::string>& needles,
                                              double maxSeconds = 15) {
    if (r.code != code)
        return ::testing::AssertionFailure() << "exit " << r.code << ", expected " << code << ": " << r.err;
    if (auto one = isOneErrorLine(r.err); !one) return one;
    for (const auto& n : needles)
        if (!contains(r.err, n)) return ::testing::AssertionFailure() << "no '" << n << "' in: " << r.err;
    if (r.seconds > maxSeconds) return ::testing::AssertionFailure() << "took " << r.seconds << " s: " << r.err;
    return ::testing::AssertionSuccess();
}

/// @brief The binary run from `dir` (so relative paths are the user's) under `timeout`
/// and `ulimit -f fileKiB`, with SIGXFSZ reset to its default action, as a batch job with
/// a file-size limit runs it (the default limit is far above any test's output). `env`
/// ("NAME=value ...") is set for the binary.
inline CliRun runIn(const std::string& dir, const std::string& args, int fileKiB = 65536, int seconds = 120,
                    const std::string& env = "") {
    static int counter = 0;
    const std::string base = tempDir() + "/run-in-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const std::string cmd = "cd " + q(dir) + " && ulimit -f " + std::to_string(fileKiB) +
                            " && exec env --default-signal=XFSZ " + env + " timeout -k 5 " + std::to_string(seconds) + " " +
                            q(VDBMARCH_BINARY) + " " + args + " >" + q(base + ".out") + " 2>" + q(base + ".err");
    const auto start = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = readFile(base + ".err", 65536);
    r.out = readFile(base + ".out", 65536);
    std::error_code ec;
    std::filesystem::remove(base + ".err", ec);
    std::filesystem::remove(base + ".out", ec);
    return r;
}

}  // namespace vdbmarch::test
