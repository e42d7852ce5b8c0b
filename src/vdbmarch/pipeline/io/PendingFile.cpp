#include "vdbmarch/pipeline/io/PendingFile.h"

#include "vdbmarch/core/Error.h"

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <set>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

namespace vdbmarch {
namespace {

// The signal handler may only touch lock-free atomics and plain memory, so live temp
// paths sit in a fixed table. Slot states: the handler claims Live -> Unlinking before
// reading the path, so a concurrent reuse of the slot can never hand it a torn string.
enum SlotState : int { Free = 0, Filling = 1, Live = 2, Unlinking = 3 };
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
struct Slot {
    std::atomic<int> state{Free};
    char path[kPathMax];
};
static_assert(std::atomic<int>::is_always_lock_free, "signal handler needs lock-free atomics");
Slot gSlots[kSlots];
std::atomic<unsigned> gCounter{0};

// The process-wide phase: a signal handler that finds a commit running only records the
// signal (the committer re-raises it at the end); a committer that finds the handler
// tearing the process down waits to die rather than touch any file.
enum Phase : int { Idle = 0, Committing = 1, Dying = 2 };
std::atomic<int> gPhase{Idle};
std::atomic<int> gDeferredSignal{0};
// Every signal whose default action ends the process without a core dump being the
// point, as farms, shells and pipes send them: SIGQUIT (Ctrl-\), SIGPIPE (a progress
// reader gone), SIGXCPU (a CPU-time limit), SIGALRM and the user signals (schedulers'
// warnings) besides the usual three. SIGKILL cannot be caught.
constexpr int kCleanedSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGXCPU, SIGALRM, SIGUSR1, SIGUSR2};

int registerTemp(const std::string& path) {
    if (path.size() >= kPathMax) return -1;  // still atomic, just not signal-cleaned
    for (int i = 0; i < kSlots; ++i) {
        int expected = Free;
        if (gSlots[i].state.compare_exchange_strong(expected, Filling)) {
            std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
            gSlots[i].state.store(Live);
            return i;
        }
    }
    return -1;
}

void unregisterTemp(int slot) {
    if (slot < 0) return;
    int expected = Live;
    // On failure the handler owns the slot and the process is about to die anyway.
    gSlots[slot].state.compare_exchange_strong(expected, Free);
}

[[noreturn]] void cleanupAndDie(int sig) {
    for (Slot& s : gSlots) {
        int expected = Live;
        if (s.state.compare_exchange_strong(expected, Unlinking)) ::unlink(s.path);
    }
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    // SA_NODEFER left sig unblocked, so this terminates with the signal's own status, as
    // the parent shell expects.
    ::raise(sig);
    ::_exit(128 + sig);
}

extern "C" void onSignal(int sig) {
    int expected = Idle;
    if (gPhase.compare_exchange_strong(expected, Dying)) cleanupAndDie(sig);
    if (expected == Committing) gDeferredSignal.store(sig);
    // expected == Dying: another invocation is already ending the process.
}

/// Holds the Committing phase for one commit; re-raises a signal deferred meanwhile.
class CommitPhase {
public:
    CommitPhase() {
        for (;;) {
            int expected = Idle;
            if (gPhase.compare_exchange_strong(expected, Committing)) return;
            if (expected == Dying)
                for (;;) ::pause();  // the handler is ending the process: touch nothing
            std::this_thread::yield();  // another thread's commit
        }
    }
    ~CommitPhase() {
        gPhase.store(Idle);
        if (const int sig = gDeferredSignal.exchange(0)) onSignal(sig);
    }
    CommitPhase(const CommitPhase&) = delete;
    CommitPhase& operator=(const CommitPhase&) = delete;
};

std::string errnoText(int e) { return std::strerror(e); }

std::string folderOf(const std::string& path) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    return dir.empty() ? "." : dir;
}

std::size_t nameMax(const std::string& dir) {
    const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
    return n > 0 ? std::size_t(n) : std::size_t(NAME_MAX);
}

/// The first `n` bytes of `s`, backed off so that no UTF-8 character is cut.
std::string utf8Prefix(const std::string& s, std::size_t n) {
    if (n >= s.size()) return s;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    return s.substr(0, n);
}

/// Flushes `path`'s data to the disk, so that a crash after the rename cannot leave an
/// empty or partial file under the final name.
void syncFile(const std::string& path, const std::string& shown) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        const int e = errno;
        throw outputError("cannot write '" + shown + "': " + errnoText(e));
    }
    const int rc = ::fsync(fd), e = errno;
    ::close(fd);
    if (rc != 0) throw outputError("cannot write '" + shown + "': fsync failed: " + errnoText(e));
}

/// Makes renames in `dir` durable; file systems that cannot sync a folder are not an error.
bool syncFolder(const std::string& dir, int& error) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        error = errno;
        return false;
    }
    const int rc = ::fsync(fd);
    error = errno;
    ::close(fd);
    return rc == 0 || error == EINVAL || error == EROFS;
}

/// One target of a commit: how its old file is kept and whether the new one is in place.
struct Step {
    PendingFile* file = nullptr;
    std::string backup;     ///< the old target's hidden name, empty when there was none
    bool moved = false;     ///< the old target was renamed away (no hard links here)
    bool placed = false;    ///< the new file is at the final path
};

/// Keeps the existing target (if any) under a hidden name: a hard link leaves the target in
/// place meanwhile; where links are impossible, a rename (the target is briefly absent).
void keepOld(Step& s) {
    const std::string& target = s.file->finalPath();
    struct stat st {};
    if (::lstat(target.c_str(), &st) != 0) return;  // nothing to keep
    if (S_ISDIR(st.st_mode)) throw outputError("cannot write '" + target + "': it is a directory");
    s.backup = hiddenSibling(target, ".vdbmarch-old-");
    if (::link(target.c_str(), s.backup.c_str()) == 0) return;
    if (::rename(target.c_str(), s.backup.c_str()) == 0) {
        s.moved = true;
        return;
    }
    const int e = errno;
    s.backup.clear();
    throw outputError("cannot write '" + target + "': cannot keep the old file aside: " + errnoText(e));
}

/// Puts every target of `steps` back as it was; returns the names it could not restore.
std::string rollBack(std::vector<Step>& steps) {
    std::string lost;
    for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
        const std::string& target = it->file->finalPath();
        if (!it->backup.empty()) {
            if ((it->placed || it->moved) && ::rename(it->backup.c_str(), target.c_str()) != 0)
                lost += "; the old '" + target + "' is kept as '" + it->backup + "'";
            else if (!it->placed && !it->moved)
                ::unlink(it->backup.c_str());
        } else if (it->placed) {
            ::unlink(target.c_str());
        }
    }
    return lost;
}

}  // namespace

std::string hiddenSibling(const std::string& finalPath, const std::string& tag) {
    const std::filesystem::path p(finalPath);
    const std::string stem = p.stem().string(), ext = p.extension().string();
    const std::string unique = tag + std::to_string(::getpid()) + "-" + std::to_string(gCounter.fetch_add(1));
    const std::size_t limit = nameMax(folderOf(finalPath));
    const std::size_t fixed = 1 + unique.size() + ext.size();
    const std::string name = "." + utf8Prefix(stem, limit > fixed ? limit - fixed : 0) + unique + ext;
    return (p.parent_path() / name).string();
}

PendingFile::PendingFile(const std::string& finalPath)
    : mFinalPath(finalPath), mTempPath(hiddenSibling(finalPath, ".vdbmarch-tmp-")) {
    // Absolute, so the handler still finds it if the process changes directory.
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(mTempPath, ec);
    mSlot = registerTemp(ec ? mTempPath : absolute.string());
}

PendingFile::~PendingFile() {
    if (!mCommitted) ::unlink(mTempPath.c_str());
    unregisterTemp(mSlot);
}

void PendingFile::commit() { commitTogether({this}); }

void commitTogether(const std::vector<PendingFile*>& files) {
    const CommitPhase phase;
    std::vector<Step> steps;
    for (PendingFile* f : files)
        if (!f->mCommitted) steps.push_back(Step{f, {}, false, false});
    for (const Step& s : steps) syncFile(s.file->mTempPath, s.file->mFinalPath);

    std::set<std::string> folders;
    try {
        for (Step& s : steps) {
            folders.insert(folderOf(s.file->mFinalPath));
            keepOld(s);
            if (std::rename(s.file->mTempPath.c_str(), s.file->mFinalPath.c_str()) != 0) {
                const int e = errno;
                throw outputError("cannot write '" + s.file->mFinalPath + "': " + errnoText(e));
            }
            s.placed = true;
        }
        for (const std::string& dir : folders) {
            int e = 0;
            if (!syncFolder(dir, e))
                throw outputError("cannot write '" + steps.front().file->mFinalPath + "': fsync of folder '" + dir +
                                  "' failed: " + errnoText(e));
        }
    } catch (const Error& e) {
        const std::string lost = rollBack(steps);
        for (const std::string& dir : folders) {
            int ignored = 0;
            syncFolder(dir, ignored);
        }
        throw outputError(std::string(e.what()) + (steps.size() > 1 ? " (no output written)" : "") + lost);
    }
    for (Step& s : steps) {
        if (!s.backup.empty()) ::unlink(s.backup.c_str());
        s.file->mCommitted = true;
        unregisterTemp(s.file->mSlot);
        s.file->mSlot = -1;
    }
}

void checkWritableDirectory(const std::string& outputPath) {
    struct stat st {};
    if (::stat(outputPath.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        throw outputError("cannot write '" + outputPath + "': it is a directory");
    }
    const std::string dir = folderOf(outputPath);
    if (::stat(dir.c_str(), &st) != 0) {
        const int e = errno;
        throw outputError("cannot write '" + outputPath + "': folder '" + dir +
                          "': " + errnoText(e));
    }
    if (!S_ISDIR(st.st_mode)) {
        throw outputError("cannot write '" + outputPath + "': '" + dir + "' is not a folder");
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
        const int e = errno;
        throw outputError("cannot write '" + outputPath + "': folder '" + dir +
                          "' is not writable: " + errnoText(e));
    }
    const std::size_t name = std::filesystem::path(outputPath).filename().string().size(), limit = nameMax(dir);
    if (name > limit) {
        throw outputError("cannot write '" + outputPath + "': its file name is " + std::to_string(name) +
                          " bytes, over the folder's limit of " + std::to_string(limit));
    }
    // The hidden temporary's path is up to ~40 bytes longer than the target's.
    if (outputPath.size() + 64 >= PATH_MAX) {
        throw outputError("cannot write '" + outputPath + "': the path is " + std::to_string(outputPath.size()) +
                          " bytes, too long for its temporary (PATH_MAX " + std::to_string(PATH_MAX) + ")");
    }
}

// A handler that does nothing, rather than SIG_IGN: the write that passes the limit then
// fails with EFBIG (an output error, its temporary removed) instead of killing the
// process, and programs vdbmarch starts (sbatch) get the default action back at exec.
extern "C" void onFileSizeLimit(int) {}

void installFileSizeLimitHandler() {
    struct sigaction old {};
    ::sigaction(SIGXFSZ, nullptr, &old);
    if (old.sa_handler == SIG_IGN) return;  // already survives the limit
    struct sigaction sa {};
    sa.sa_handler = onFileSizeLimit;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGXFSZ, &sa, nullptr);
}

void restoreDefaultSignals() {
    for (int sig : kCleanedSignals) ::signal(sig, SIG_DFL);
    ::signal(SIGXFSZ, SIG_DFL);
}

void installSignalCleanup() {
    static std::atomic<bool> installed{false};
    if (installed.exchange(true)) return;
    installFileSizeLimitHandler();
    for (int sig : kCleanedSignals) {
        struct sigaction old {};
        ::sigaction(sig, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
        struct sigaction sa {};
        sa.sa_handler = onSignal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_NODEFER;
        ::sigaction(sig, &sa, nullptr);
    }
}

}  // namespace vdbmarch
