#pragma once
/// @file VdbReader.h
/// Bounded reads of a .vdb file's bytes for the layout pre-read (VdbLayout.h): nothing is
/// read or skipped past the end, and every failure names the file and the byte. The
/// format constants are those of OpenVDB 10's io::Archive and io/Compression.h; no
/// OpenVDB header is included: the pre-read must not depend on what it guards against.
#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "vdbmarch/core/Error.h"

namespace vdbmarch::vdbfile {

constexpr std::int64_t kMagic = 0x56444220;
constexpr unsigned kOldestVersion = 222;  // node-mask compression: OpenVDB 1.1 (2013)
constexpr unsigned kNewestVersion = 224;  // multipass I/O: OpenVDB 6 and later
constexpr unsigned kGridInstancing = 216;
constexpr std::uint32_t kCompressZip = 0x1, kCompressMask = 0x2, kCompressBlosc = 0x4;
constexpr char kHalfSuffix[] = "_HalfFloat";

/// Where the bytes come from: a file (pread through a window) or memory.
class ByteSource {
public:
    virtual ~ByteSource() = default;
    /// Copies n bytes at pos (pos + n <= size() is checked by the caller).
    virtual void copy(std::uint64_t pos, char* out, std::size_t n) = 0;
};

class MemorySource final : public ByteSource {
public:
    explicit MemorySource(const char* data) : mData(data) {}
    void copy(std::uint64_t pos, char* out, std::size_t n) override { std::memcpy(out, mData + pos, n); }

private:
    const char* mData;
};

class FileSource final : public ByteSource {
public:
    FileSource(const std::string& path, int fd, std::uint64_t size) : mPath(path), mFd(fd), mSize(size) {}
    void copy(std::uint64_t pos, char* out, std::size_t n) override;

private:
    void fill(std::uint64_t pos);

    std::string mPath;
    int mFd;
    std::uint64_t mSize;
    std::vector<char> mWindow = std::vector<char>(1 << 16);
    std::uint64_t mWinPos = 0;
    std::size_t mWinLen = 0;
};

/// Sequential, bounded reads: nothing is read or skipped past `end()`.
class Reader {
public:
    Reader(const std::string& path, ByteSource& src, std::uint64_t size) : mPath(path), mSrc(src), mSize(size) {}

    std::uint64_t pos() const { return mPos; }
    std::uint64_t size() const { return mSize; }
    std::uint64_t remaining() const { return mSize - mPos; }
    void seek(std::uint64_t pos) { mPos = pos; }

    [[noreturn]] void fail(const std::string& what) const {
        throw inputError(fmt::format("{}: corrupt VDB file: {}{} (at byte {} of {})", mPath, mContext, what, mPos, mSize));
    }
    void need(std::uint64_t n, const char* what) const {
        if (n > remaining())
            throw inputError(fmt::format("{}: truncated or corrupt VDB file: {}{} at byte {} needs {} bytes, {} left",
                                         mPath, mContext, what, mPos, n, remaining()));
    }
    void bytes(void* out, std::size_t n, const char* what) {
        need(n, what);
        mSrc.copy(mPos, static_cast<char*>(out), n);
        mPos += n;
    }
    template <class T>
    T get(const char* what) {
        T v{};
        bytes(&v, sizeof(T), what);
        return v;
    }
    void skip(std::uint64_t n, const char* what) {
        need(n, what);
        mPos += n;
    }
    /// An OpenVDB string: uint32 length, then the bytes.
    std::string string(const char* what, std::uint32_t maxLen = 0xffffffffu) {
        const auto n = get<std::uint32_t>(what);
        need(n, what);
        if (n > maxLen) fail(fmt::format("{} of {} bytes (at most {})", what, n, maxLen));
        std::string s(n, '\0');
        bytes(s.data(), n, what);
        return s;
    }
    void setContext(std::string c) { mContext = std::move(c); }
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
    ByteSource& mSrc;
    std::uint64_t mSize, mPos = 0;
    std::string mContext;
};

/// Byte size of a metadata value OpenVDB reads with a fixed size (ignoring the size it
/// was given), 0 for variable-size or unknown types.
std::uint32_t fixedMetadataSize(const std::string& type);

/// A blosc 1.x header: 16 bytes, nbytes at 4, cbytes at 12 (little endian).
/// `padded`: OpenVDB's stream compression pads arrays of up to 128 bytes to 128.
void checkBloscHeader(Reader& in, std::uint64_t chunkBytes, std::uint64_t expectBytes, const char* what,
                      bool padded = false);

/// io::readData's chunk: a blosc or zip block with an int64 size prefix (negative or
/// zero: that many raw bytes follow), or raw bytes.
void skipDataChunk(Reader& in, std::uint32_t compression, std::uint64_t bytes, const char* what);

/// The same chunk decoded into `out` (`bytes` of it): raw bytes copied, a zip block
/// inflated with zlib, a blosc block decompressed with blosc, each checked to give exactly
/// `bytes` (io::unzipFromStream, io::bloscFromStream).
void readDataChunk(Reader& in, std::uint32_t compression, std::uint64_t bytes, const char* what, char* out);

}  // namespace vdbmarch::vdbfile
