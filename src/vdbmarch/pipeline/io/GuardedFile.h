#pragma once
/// @file GuardedFile.h
/// The one door for every file the pipeline opens or inspects besides the .vdb reader's
/// own (tiles, existing targets, colour configs, scene files, logs): regular files only,
/// opened without blocking (a FIFO without a writer, a terminal, /dev/zero or a folder
/// named where a file belongs is refused by what it is, never waited on or read for
/// ever), reads bounded by the caller, every write checked. Callers word the error for
/// the user; problem() says what went wrong in a few words.
#include <cstdint>
#include <cstdio>
#include <string>

namespace vdbmarch {

/// @brief `path` fit for one error line: control bytes escaped, and a path over 240
/// bytes shown as its first and last 100 with the count of those left out.
std::string shownPath(const std::string& path);

/// @brief One phrase for a file that failed the guard: "<what> '<path>' is a FIFO or
/// pipe, not a regular file" for what the file is, "cannot <verb> <what> '<path>': <why>"
/// for an open or read that failed. `path` is shown through shownPath().
std::string guardMessage(const std::string& what, const std::string& path, const std::string& problem,
                         const std::string& verb = "read");

/// @brief A regular file open for reading (O_NONBLOCK for the open, then blocking reads).
class GuardedInput {
public:
    explicit GuardedInput(const std::string& path);
    ~GuardedInput();
    GuardedInput(const GuardedInput&) = delete;
    GuardedInput& operator=(const GuardedInput&) = delete;

    bool ok() const { return mFd >= 0; }
    /// e.g. "no such file", "is a FIFO or pipe, not a regular file", "Permission denied".
    const std::string& problem() const { return mProblem; }
    bool missing() const { return mMissing; }
    int fd() const { return mFd; }
    std::uint64_t size() const { return mSize; }

    /// @brief Reads `n` bytes at `offset`; false (with problem() set) on an error or end
    /// of file before `n` bytes.
    bool readAt(std::uint64_t offset, char* out, std::size_t n);
    /// @brief The whole file if it holds at most `maxBytes` (one byte more is read, in case
    /// it grows meanwhile); false with problem() set otherwise.
    bool readAll(std::uint64_t maxBytes, std::string& out);

private:
    int mFd = -1;
    std::uint64_t mSize = 0;
    bool mMissing = false;
    std::string mProblem;
};

/// @brief `path` opened for appending (created if absent) as a stdio stream, e.g. a log;
/// never a FIFO or device. nullptr with `problem` set when it cannot be. The caller checks
/// std::ferror / std::fclose: a full disk must not pass silently.
std::FILE* openForAppend(const std::string& path, std::string& problem);

}  // namespace vdbmarch
