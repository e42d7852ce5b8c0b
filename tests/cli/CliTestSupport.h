#pragma once
/// @file CliTestSupport.h
/// Helpers for the tests that run the real `vdbmarch` binary: a fresh folder per test,
/// shell quoting, a resource-guarded runner for hostile inputs, and the checks every
/// failing run must pass (exit code, exactly one stderr line, nothing left behind).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/TestVolumes.h"

namespace vdbmarch::test {

/// @brief A fresh, empty folder under tempDir(), removed with its contents at scope end.
class CliScratch {
public:
    CliScratch() {
        std::string pattern = tempDir() + "/cli-XXXXXX";
        if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed: " + pattern);
        mPath = pattern;
    }
    ~CliScratch() {
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    CliScratch(const CliScratch&) = delete;
    CliScratch& operator=(const CliScratch&) = delete;

    std::string path() const { return mPath.string(); }
    std::string file(const std::string& name) const { return (mPath / name).string(); }

private:
    std::filesystem::path mPath;
};

/// @brief `s` in single quotes for /bin/sh (no single quotes expected in test paths).
inline std::string q(const std::string& s) { return "'" + s + "'"; }

inline std::string readFile(const std::string& path, std::size_t maxBytes = std::string::npos) {
    std::ifstream in(path, std::ios::binary);
    std::string s;
    if (maxBytes == std::string::npos) {
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }
    s.resize(maxBytes);
    in.read(s.data(), static_cast<std::streamsize>(maxBytes));
    s.resize(static_cast<std::size_t>(in.gcount()));
    return s;
}

inline void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

struct CliRun {
    int code = -1;       ///< exit status; 124 = timed out, > 128 = killed by a signal
    std::string out;     ///< at most the first 64 KiB
    std::string err;     ///< at most the first 64 KiB
    std::uintmax_t errBytes = 0;
    double seconds = 0;
};

/// @brief Runs the binary like test::runCli, but for inputs that might make it run away:
/// under `timeout` (exit 124 when exceeded), an address-space limit (8 GiB unless told)
/// and a 16 MiB file-size limit, so that a regression fails this test instead of swapping
/// the machine or filling the disk. The limits are far above what a 48x32 render needs.
/// `env` ("NAME=value ...") is set for the binary only.
/// `wrapper` goes before the binary, e.g. "setpriv --reuid=65534 ... " to run as nobody.
inline CliRun runGuarded(const std::string& args, int timeoutSeconds, std::uint64_t memoryKiB = 8388608,
                         const std::string& env = "", const std::string& wrapper = "") {
    static int counter = 0;
    const std::string base = tempDir() + "/guarded" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
#if VDBMARCH_BINARY_SANITIZED
    // The binary's AddressSanitizer reserves terabytes of virtual shadow memory: no
    // address-space cap. (The build says so: the drivers' own code is not instrumented.)
    (void)memoryKiB;
    const std::string memoryCap;
#else
    const std::string memoryCap = "ulimit -v " + std::to_string(memoryKiB) + " 2>/dev/null; ";
#endif
    const std::string cmd = memoryCap + "ulimit -f 32768 2>/dev/null; exec env " + env + " timeout -k 5 " +
                            std::to_string(timeoutSeconds) + " " + wrapper + q(VDBMARCH_BINARY) + " " + args + " >" + base +
                            ".out 2>" + base + ".err";
    const auto start = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::error_code ec;
    r.errBytes = std::filesystem::file_size(base + ".err", ec);
    r.out = readFile(base + ".out", 65536);
    r.err = readFile(base + ".err", 65536);
    std::filesystem::remove(base + ".out", ec);
    std::filesystem::remove(base + ".err", ec);
    return r;
}

/// @brief Number of lines in `s` (a final line without '\n' counts).
inline int lineCount(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    if (!s.empty() && s.back() != '\n') ++n;
    return n;
}

/// @brief The error contract of the CLI: exactly one line, "vdbmarch: error: ...\n".
inline ::testing::AssertionResult isOneErrorLine(const std::string& err) {
    if (lineCount(err) != 1 || err.back() != '\n')
        return ::testing::AssertionFailure() << "stderr is not exactly one line: [" << err << "]";
    if (err.rfind("vdbmarch: error: ", 0) != 0)
        return ::testing::AssertionFailure() << "stderr does not start with 'vdbmarch: error: ': [" << err << "]";
    return ::testing::AssertionSuccess();
}

/// @brief Nothing that looks like an output or a temporary is in `dir`.
inline ::testing::AssertionResult leftNothingIn(const std::string& dir) {
    std::vector<std::string> bad;
    for (const char* needle : {".vdbmarch-tmp", ".exr", ".png"})
        for (const auto& f : filesContaining(dir, needle)) bad.push_back(f);
    if (bad.empty()) return ::testing::AssertionSuccess();
    auto r = ::testing::AssertionFailure() << "left behind:";
    for (const auto& f : bad) r << " " << f;
    return r;
}

/// @brief Runs `cmd` through /bin/sh; returns its exit status, its stdout and stderr
/// together into `out` if given.
inline int shell(const std::string& cmd, std::string* out = nullptr) {
    static int n = 0;
    const std::string log = tempDir() + "/shell-" + std::to_string(::getpid()) + "-" + std::to_string(n++);
    const int status = std::system((cmd + " >" + q(log) + " 2>&1").c_str());
    if (out) *out = readFile(log);
    std::error_code ec;
    std::filesystem::remove(log, ec);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// @brief Whether `s` contains `needle`.
inline bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

}  // namespace vdbmarch::test
