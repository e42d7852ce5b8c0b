#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vdbmarch {
namespace {

const char* notRegular(mode_t mode) {
    if (S_ISDIR(mode)) return "is a directory, not a regular file";
    if (S_ISFIFO(mode)) return "is a FIFO or pipe, not a regular file";
    if (S_ISCHR(mode)) return "is a character device, not a regular file";
    if (S_ISBLK(mode)) return "is a block device, not a regular file";
    if (S_ISSOCK(mode)) return "is a socket, not a regular file";
    return S_ISREG(mode) ? nullptr : "is not a regular file";
}

/// Opens with O_NONBLOCK, refuses what is not a regular file, then clears O_NONBLOCK.
int openRegular(const std::string& path, int flags, std::string& problem, bool* missing, std::uint64_t* size) {
    if (path.find('\0') != std::string::npos) {
        problem = "the path contains a NUL byte";
        return -1;
    }
    const int fd = ::open(path.c_str(), flags | O_NONBLOCK | O_CLOEXEC | O_NOCTTY, 0666);
    if (fd < 0) {
        const int e = errno;
        if (missing) *missing = e == ENOENT;
        // ENXIO: a FIFO without a reader, opened for writing without blocking.
        problem = e == ENOENT   ? "no such file"
                  : e == EISDIR ? "is a directory, not a regular file"
                  : e == ENXIO  ? "is a FIFO or pipe, not a regular file"
                                : std::strerror(e);
        return -1;
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        problem = std::strerror(errno);
        ::close(fd);
        return -1;
    }
    if (const char* why = notRegular(st.st_mode)) {
        problem = why;
        ::close(fd);
        return -1;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    if (size) *size = std::uint64_t(st.st_size);
    return fd;
}

}  // namespace

std::string shownPath(const std::string& path) {
    std::string s;
    for (unsigned char c : path) {
        if (c < 0x20 || c == 0x7f) {
            static const char* hex = "0123456789abcdef";
            s += "\\x";
            s += hex[c >> 4];
            s += hex[c & 15];
        } else {
            s += char(c);
        }
    }
    constexpr std::size_t kMax = 240, kKeep = 100;
    if (s.size() <= kMax) return s;
    return s.substr(0, kKeep) + "[... " + std::to_string(s.size() - 2 * kKeep) + " bytes ...]" +
           s.substr(s.size() - kKeep);
}

std::string guardMessage(const std::string& what, const std::string& path, const std::string& problem,
                         const std::string& verb) {
    if (problem.rfind("is ", 0) == 0 || problem.rfind("grew ", 0) == 0)
        return what + " '" + shownPath(path) + "' " + problem;
    return "cannot " + verb + " " + what + " '" + shownPath(path) + "': " + problem;
}

GuardedInput::GuardedInput(const std::string& path) {
    mFd = openRegular(path, O_RDONLY, mProblem, &mMissing, &mSize);
}

GuardedInput::~GuardedInput() {
    if (mFd >= 0) ::close(mFd);
}

bool GuardedInput::readAt(std::uint64_t offset, char* out, std::size_t n) {
    while (n > 0) {
        const ssize_t got = ::pread(mFd, out, n, off_t(offset));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) {
            mProblem = got < 0 ? std::strerror(errno) : "ends early";
            return false;
        }
        out += got;
        n -= std::size_t(got);
        offset += std::uint64_t(got);
    }
    return true;
}

bool GuardedInput::readAll(std::uint64_t maxBytes, std::string& out) {
    if (mSize > maxBytes) {
        mProblem = "is " + std::to_string(mSize) + " bytes, over the limit of " + std::to_string(maxBytes) + " bytes";
        return false;
    }
    out.assign(std::size_t(maxBytes < mSize + 1 ? maxBytes + 1 : mSize + 1), '\0');
    std::size_t got = 0;
    while (got < out.size()) {
        const ssize_t n = ::pread(mFd, out.data() + got, out.size() - got, off_t(got));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            mProblem = std::strerror(errno);
            return false;
        }
        if (n == 0) break;
        got += std::size_t(n);
    }
    if (got > maxBytes) {
        mProblem = "grew over the limit of " + std::to_string(maxBytes) + " bytes while read";
        return false;
    }
    out.resize(got);
    return true;
}

std::FILE* openForAppend(const std::string& path, std::string& problem) {
    const int fd = openRegular(path, O_WRONLY | O_APPEND | O_CREAT, problem, nullptr, nullptr);
    if (fd < 0) return nullptr;
    std::FILE* f = ::fdopen(fd, "a");
    if (!f) {
        problem = std::strerror(errno);
        ::close(fd);
    }
    return f;
}

}  // namespace vdbmarch
