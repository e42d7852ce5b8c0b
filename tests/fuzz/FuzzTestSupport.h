#pragma once
/// @file FuzzTestSupport.h
/// Running the real `vdbmarch` binary on hostile files: in its own process group (so a
/// timeout also kills the isolated reader it forks), under an address-space cap (not
/// under ASan, whose shadow memory is terabytes of address space) and a file-size cap,
/// with its peak memory measured (wait4: the maximum over it and its reaped children).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "cli/CliTestSupport.h"

namespace vdbmarch::test {

struct HostileRun {
    int code = -1;            ///< exit status when it exited
    int signal = 0;           ///< the signal that ended it, 0 if it exited
    bool timedOut = false;
    std::string err;          ///< its stderr (first 64 KiB)
    double seconds = 0;
    long maxRssKiB = 0;
};

inline HostileRun runHostile(const std::vector<std::string>& args, double timeoutSeconds) {
    static int counter = 0;
    const std::string errPath = tempDir() + "/hostile" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".err";
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);
        const int devnull = ::open("/dev/null", O_RDWR);
        const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(devnull, 0);
        ::dup2(devnull, 1);
        ::dup2(err, 2);
#if !VDBMARCH_BINARY_SANITIZED
        const rlimit as{rlim_t(6) << 30, rlim_t(6) << 30};
        ::setrlimit(RLIMIT_AS, &as);
#endif
        const rlimit fsize{rlim_t(32) << 20, rlim_t(32) << 20};
        ::setrlimit(RLIMIT_FSIZE, &fsize);
        std::vector<char*> argv;
        static std::string binary = VDBMARCH_BINARY;
        argv.push_back(binary.data());
        std::vector<std::string> copy = args;
        for (auto& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(binary.c_str(), argv.data());
        ::_exit(127);
    }
    HostileRun r;
    int status = 0;
    rusage ru{};
    for (;;) {
        const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) break;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeoutSeconds) {
            r.timedOut = true;
            ::kill(-pid, SIGKILL);
            ::kill(pid, SIGKILL);
            ::wait4(pid, &status, 0, &ru);
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.maxRssKiB = ru.ru_maxrss;
    if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    ::kill(-pid, SIGKILL);  // nothing of it may outlive the run
    r.err = readFile(errPath, 65536);
    std::error_code ec;
    std::filesystem::remove(errPath, ec);
    return r;
}

/// @brief The contract on a hostile input: exit 0 (still valid; stderr holds only our own
/// warnings) or exit 3 with exactly one error line; no signal, no timeout.
inline ::testing::AssertionResult endsCleanly(const HostileRun& r) {
    if (r.timedOut) return ::testing::AssertionFailure() << "timed out after " << r.seconds << " s";
    if (r.signal) return ::testing::AssertionFailure() << "killed by signal " << r.signal << "; stderr: " << r.err;
    if (r.code == 3) return isOneErrorLine(r.err);
    if (r.code != 0) return ::testing::AssertionFailure() << "exit " << r.code << "; stderr: " << r.err;
    std::size_t at = 0;
    while (at < r.err.size()) {
        const std::size_t nl = r.err.find('\n', at);
        const std::string line = r.err.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
        if (line.rfind("vdbmarch: warning: ", 0) != 0)
            return ::testing::AssertionFailure() << "exit 0 with a stray stderr line: [" << line << "]";
        if (nl == std::string::npos) break;
        at = nl + 1;
    }
    return ::testing::AssertionSuccess();
}

}  // namespace vdbmarch::test
