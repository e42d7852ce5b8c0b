#include "vdbmarch/output/PendingFile.h"

#include "vdbmarch/core/Error.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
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

extern "C" void cleanupAndReraise(int sig) {
    for (Slot& s : gSlots) {
        int expected = Live;
        if (s.state.compare_exchange_strong(expected, Unlinking)) ::unlink(s.path);
    }
    // SA_RESETHAND restored the default action and SA_NODEFER leaves sig unblocked,
    // so this terminates with the signal's own status, as the parent shell expects.
    ::raise(sig);
    ::_exit(128 + sig);
}

std::string errnoText(int e) { return std::strerror(e); }

}  // namespace

PendingFile::PendingFile(const std::string& finalPath) : mFinalPath(finalPath) {
    const std::filesystem::path p(finalPath);
    const std::string tempName = "." + p.stem().string() + ".vdbmarch-tmp-" +
                                 std::to_string(::getpid()) + "-" +
                                 std::to_string(gCounter.fetch_add(1)) + p.extension().string();
    mTempPath = (p.parent_path() / tempName).string();
    // Absolute, so the handler still finds it if the process changes directory.
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(mTempPath, ec);
    mSlot = registerTemp(ec ? mTempPath : absolute.string());
}

PendingFile::~PendingFile() {
    if (!mCommitted) ::unlink(mTempPath.c_str());
    unregisterTemp(mSlot);
}

void PendingFile::commit() {
    if (mCommitted) return;
    if (std::rename(mTempPath.c_str(), mFinalPath.c_str()) != 0) {
        const int e = errno;
        throw outputError("cannot write '" + mFinalPath + "': rename from '" + mTempPath +
                          "' failed: " + errnoText(e));
    }
    mCommitted = true;
    unregisterTemp(mSlot);
    mSlot = -1;
}

void checkWritableDirectory(const std::string& outputPath) {
    struct stat st {};
    if (::stat(outputPath.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        throw outputError("cannot write '" + outputPath + "': it is a directory");
    }
    std::string dir = std::filesystem::path(outputPath).parent_path().string();
    if (dir.empty()) dir = ".";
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
}

void installSignalCleanup() {
    static std::atomic<bool> installed{false};
    if (installed.exchange(true)) return;
    for (int sig : {SIGINT, SIGTERM}) {
        struct sigaction old {};
        ::sigaction(sig, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
        struct sigaction sa {};
        sa.sa_handler = cleanupAndReraise;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND | SA_NODEFER;
        ::sigaction(sig, &sa, nullptr);
    }
}

}  // namespace vdbmarch
