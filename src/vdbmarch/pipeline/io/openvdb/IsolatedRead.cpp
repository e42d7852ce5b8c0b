#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <new>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

#if defined(__SANITIZE_ADDRESS__)
#define VDBMARCH_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VDBMARCH_ASAN 1
#endif
#endif

namespace vdbmarch {

namespace {

// Status bytes of the child's reply.
constexpr char kOk = 'O', kError = 'X', kNoMemory = 'M', kOther = 'E';

[[maybe_unused]] std::uint64_t mappedBytes() {
    // /proc/self/statm: total program size in pages (what RLIMIT_AS counts).
    std::ifstream statm("/proc/self/statm");
    std::uint64_t pages = 0;
    if (!(statm >> pages)) return 0;
    return pages * std::uint64_t(::sysconf(_SC_PAGESIZE));
}

void setLimit(int resource, rlim_t soft, rlim_t hard) {
    rlimit cur{};
    if (::getrlimit(resource, &cur) != 0) return;
    rlimit lim{std::min(soft, cur.rlim_max), std::min(hard, cur.rlim_max)};
    ::setrlimit(resource, &lim);
}

bool writeAll(int fd, const void* data, std::size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return false;
        p += w;
        n -= std::size_t(w);
    }
    return true;
}

[[noreturn]] void childMain(int out, const ReadLimits& limits, const std::function<std::string()>& work) {
    // Nothing the library prints (warnings, sanitizer reports) reaches the terminal.
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
        ::dup2(devnull, 0);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
    }
    restoreDefaultSignals();
    ::signal(SIGPIPE, SIG_IGN);
    setLimit(RLIMIT_CORE, 0, 0);
    const rlim_t cpu = rlim_t(std::ceil(limits.cpuSeconds));
    setLimit(RLIMIT_CPU, cpu, cpu + 2);
#if !defined(VDBMARCH_ASAN)
    // (AddressSanitizer reserves terabytes of shadow address space: no cap there.)
    if (limits.memoryBytes > 0) {
        const rlim_t as = rlim_t(mappedBytes() + limits.memoryBytes);
        setLimit(RLIMIT_AS, as, as);
    }
#endif
    char status = kOther;
    std::int32_t kind = 0;
    std::string payload;
    try {
        // Worker threads do not survive fork(); run TBB on this thread alone.
        tbb::task_arena arena(1);
        arena.execute([&] { payload = work(); });
        status = kOk;
    } catch (const Error& e) {
        status = kError;
        kind = static_cast<std::int32_t>(e.kind());
        payload = e.what();
    } catch (const std::bad_alloc&) {
        status = kNoMemory;
        payload.clear();
    } catch (const std::exception& e) {
        status = kOther;
        payload = e.what();
    } catch (...) {
        status = kOther;
        payload = "unknown exception";
    }
    const std::uint64_t n = payload.size();
    const bool ok = writeAll(out, &status, 1) && writeAll(out, &kind, sizeof kind) && writeAll(out, &n, sizeof n) &&
                    writeAll(out, payload.data(), payload.size());
    ::_exit(ok ? 0 : 70);
}

/// fork() copies the calling thread only. A TBB worker still leaving its last task (freeing
/// memory, updating TBB's own tables) can hold a lock at that instant; the child then waits on
/// it forever (once in CI, under ASan, after the test had just written a file with OpenVDB).
/// Joining TBB's workers first leaves nothing of TBB running; TBB starts new workers on its
/// next use. Where TBB cannot stop (the caller is inside a parallel region or holds an
/// arena), finalize declines and the fork goes ahead with the workers idle.
void quiesceTbb() {
    tbb::task_scheduler_handle handle{tbb::attach{}};
    (void)tbb::finalize(handle, std::nothrow);
}

double cpuSeconds(const rusage& ru) {
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

std::string signalName(int sig) {
    const char* s = ::strsignal(sig);
    return fmt::format("signal {}{}{}", sig, s ? ": " : "", s ? s : "");
}

}  // namespace

ReadLimits readLimitsFor(const VdbLayout& layout, std::uint64_t memoryBound) {
    ReadLimits l;
    // A stream-written file is read whole when it is opened.
    if (!layout.hasGridOffsets)
        for (std::size_t i = 0; i < layout.grids.size(); ++i) memoryBound += layout.gridMemoryBound(i);
    // The tree, a serialised copy of it for the hand-back, and room for the libraries.
    l.memoryBytes = 2 * memoryBound + 2 * layout.fileBytes + (std::uint64_t(1) << 30);
    const double gib = double(layout.fileBytes) / double(std::uint64_t(1) << 30);
    l.cpuSeconds = 30 + 60 * gib;
    l.wallSeconds = 2 * l.cpuSeconds + 10;
    return l;
}

namespace {

/// What the parent saw of one child.
struct ChildResult {
    std::string reply;
    bool timedOut = false, tooLong = false;
    int status = 0;
    rusage usage{};
};

/// Reads the child's reply while it runs (a full pipe would block it), up to the deadline
/// and the size bound, killing it past either; then reaps it.
ChildResult collect(int fd, pid_t pid, const ReadLimits& limits) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limits.wallSeconds);
    const std::uint64_t maxReply = limits.memoryBytes > 0 ? limits.memoryBytes : ~std::uint64_t(0);
    ChildResult r;
    std::vector<char> chunk(1 << 16);
    for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            r.timedOut = true;
            break;
        }
        pollfd p{fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, int(std::min<long long>(left.count(), 1000)));
        if (ready < 0 && errno == EINTR) continue;
        if (ready == 0) continue;
        const ssize_t n = ::read(fd, chunk.data(), chunk.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;  // EOF: the child is done (or died)
        if (r.reply.size() + std::size_t(n) > maxReply) {
            r.tooLong = true;
            break;
        }
        r.reply.append(chunk.data(), std::size_t(n));
    }
    ::close(fd);
    if (r.timedOut || r.tooLong) ::kill(pid, SIGKILL);
    while (::wait4(pid, &r.status, 0, &r.usage) < 0 && errno == EINTR) {
    }
    return r;
}

/// The payload of a child that succeeded, or the error its end names; `stalled` set when
/// it timed out without working (the caller tries once more).
std::string outcome(const std::string& path, const ReadLimits& limits, ChildResult& r, bool* stalled) {
    if (r.timedOut) {
        // A reader that used almost no CPU in all that time was blocked, not busy with the
        // file: say so (the caller tries once more) rather than call a good file hostile.
        const double cpu = cpuSeconds(r.usage);
        if (cpu < 0.1 * limits.wallSeconds) {
            *stalled = true;
            throw inputError(fmt::format("{}: reading the file stalled ({:.1f} s of CPU in {:.0f} s); is it on a "
                                         "mount that stopped answering?", path, cpu, limits.wallSeconds));
        }
        throw inputError(fmt::format("{}: reading the file took longer than {:.0f} s; the file is corrupt or hostile",
                                     path, limits.wallSeconds));
    }
    if (r.tooLong) throw inputError(fmt::format("{}: reading the file produced more data than it can hold", path));
    if (WIFSIGNALED(r.status)) {
        const int sig = WTERMSIG(r.status);
        if (sig == SIGXCPU || (sig == SIGKILL && r.reply.empty()))
            throw inputError(fmt::format("{}: reading the file used more than {:.0f} s of CPU (or was killed); the "
                                         "file is corrupt or hostile", path, limits.cpuSeconds));
        throw inputError(fmt::format("{}: OpenVDB's reader crashed on this file ({}); the file is corrupt", path,
                                     signalName(sig)));
    }
    const std::size_t head = 1 + sizeof(std::int32_t) + sizeof(std::uint64_t);
    std::uint64_t n = 0;
    if (r.reply.size() >= head) std::memcpy(&n, r.reply.data() + 1 + sizeof(std::int32_t), sizeof n);
    if (!WIFEXITED(r.status) || WEXITSTATUS(r.status) != 0 || r.reply.size() < head || r.reply.size() - head != n)
        throw inputError(fmt::format("{}: OpenVDB's reader failed on this file (exit status {}); the file is corrupt",
                                     path, WIFEXITED(r.status) ? WEXITSTATUS(r.status) : -1));
    const char code = r.reply[0];
    std::int32_t kind = 0;
    std::memcpy(&kind, r.reply.data() + 1, sizeof kind);
    r.reply.erase(0, head);  // in place: the payload can be as large as the tree
    std::string& payload = r.reply;
    switch (code) {
        case kOk: return std::move(payload);
        case kError:
            if (kind < 1 || kind > 4) kind = int(ErrorKind::Input);
            throw Error(static_cast<ErrorKind>(kind), payload);
        case kNoMemory:
            throw inputError(fmt::format("{}: reading the file needs more memory than its contents justify (over "
                                         "{} MiB); the file is corrupt", path, limits.memoryBytes >> 20));
        default:
            throw inputError(fmt::format("{}: cannot read ({}); the file may be truncated or corrupt", path,
                                         singleLine(payload)));
    }
}

std::string runIsolatedOnce(const std::string& path, const ReadLimits& limits,
                            const std::function<std::string()>& work, bool* stalled) {
    quiesceTbb();
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(ErrorKind::Other, fmt::format("pipe: {}", std::strerror(errno)));
    std::fflush(nullptr);  // nothing buffered may be written twice
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int err = errno;
        ::close(fds[0]);
        ::close(fds[1]);
        throw Error(ErrorKind::Other, fmt::format("fork: {}", std::strerror(err)));
    }
    if (pid == 0) {
        ::close(fds[0]);
        childMain(fds[1], limits, work);
    }
    ::close(fds[1]);

    ChildResult r = collect(fds[0], pid, limits);
    return outcome(path, limits, r, stalled);
}

}  // namespace

std::string runIsolated(const std::string& path, const ReadLimits& limits, const std::function<std::string()>& work) {
    bool stalled = false;
    try {
        return runIsolatedOnce(path, limits, work, &stalled);
    } catch (const Error&) {
        if (!stalled) throw;
    }
    stalled = false;
    return runIsolatedOnce(path, limits, work, &stalled);
}

}  // namespace vdbmarch
