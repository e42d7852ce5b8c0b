#include "vdbmarch/pipeline/io/openvdb/layout/VdbReader.h"

#include <blosc.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <map>

namespace vdbmarch::vdbfile {

void FileSource::copy(std::uint64_t pos, char* out, std::size_t n) {
    while (n > 0) {
        if (pos < mWinPos || pos >= mWinPos + mWinLen) fill(pos);
        const std::size_t off = std::size_t(pos - mWinPos);
        const std::size_t take = std::min(n, mWinLen - off);
        std::memcpy(out, mWindow.data() + off, take);
        out += take;
        pos += take;
        n -= take;
    }
}

void FileSource::fill(std::uint64_t pos) {
    const std::size_t want = std::size_t(std::min<std::uint64_t>(mWindow.size(), mSize - pos));
    std::size_t got = 0;
    while (got < want) {
        const ssize_t r = ::pread(mFd, mWindow.data() + got, want - got, off_t(pos + got));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0)
            throw inputError(fmt::format("{}: read error at byte {}: {}", mPath, pos + got,
                                         r < 0 ? std::strerror(errno) : "the file shrank while being read"));
        got += std::size_t(r);
    }
    mWinPos = pos;
    mWinLen = want;
}

std::uint32_t fixedMetadataSize(const std::string& type) {
    static const std::map<std::string, std::uint32_t> sizes = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8},  {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24},  {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}, {"ptidx32", 4}, {"ptidx64", 8},
        {"ptdataidx32", 4}, {"ptdataidx64", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

void checkBloscHeader(Reader& in, std::uint64_t chunkBytes, std::uint64_t expectBytes, const char* what,
                      bool padded) {
    if (chunkBytes < 16) in.fail(fmt::format("{}: blosc block of {} bytes is shorter than its header", what, chunkBytes));
    unsigned char h[16];
    const std::uint64_t at = in.pos();
    in.bytes(h, 16, what);
    in.seek(at);
    auto u32 = [&](int o) { return std::uint32_t(h[o]) | std::uint32_t(h[o + 1]) << 8 | std::uint32_t(h[o + 2]) << 16 |
                                   std::uint32_t(h[o + 3]) << 24; };
    const bool pad = padded && u32(4) == 128 && expectBytes <= 128;
    if ((u32(4) != expectBytes && !pad) || u32(12) != chunkBytes)
        in.fail(fmt::format("{}: blosc block header says {} bytes from {}, the stream expects {} from {}", what, u32(4),
                            u32(12), expectBytes, chunkBytes));
}

void skipDataChunk(Reader& in, std::uint32_t compression, std::uint64_t bytes, const char* what) {
    if (compression & (kCompressBlosc | kCompressZip)) {
        const auto n = in.get<std::int64_t>(what);
        if (n <= 0) {
            // Negative: an uncompressed block; OpenVDB reads -n bytes into a buffer of `bytes`.
            if (n == INT64_MIN || std::uint64_t(-n) != bytes)
                in.fail(fmt::format("{}: uncompressed block of {} bytes where {} are expected", what,
                                    n == INT64_MIN ? std::string("2^63") : std::to_string(-n), bytes));
            in.skip(bytes, what);
            return;
        }
        in.need(std::uint64_t(n), what);
        if (compression & kCompressBlosc) checkBloscHeader(in, std::uint64_t(n), bytes, what);
        in.skip(std::uint64_t(n), what);
        return;
    }
    in.skip(bytes, what);
}

void readDataChunk(Reader& in, std::uint32_t compression, std::uint64_t bytes, const char* what, char* out) {
    if (!(compression & (kCompressBlosc | kCompressZip))) return in.bytes(out, bytes, what);
    const std::uint64_t at = in.pos();
    const auto n = in.get<std::int64_t>(what);
    if (n <= 0) {
        in.seek(at);
        skipDataChunk(in, compression, bytes, what);  // checks the raw block's size
        in.seek(at + 8);
        return in.bytes(out, bytes, what);
    }
    in.need(std::uint64_t(n), what);
    if (compression & kCompressBlosc) checkBloscHeader(in, std::uint64_t(n), bytes, what);
    std::vector<char> packed(static_cast<std::size_t>(n));
    in.bytes(packed.data(), packed.size(), what);
    if (compression & kCompressBlosc) {
        const int got = blosc_decompress_ctx(packed.data(), out, bytes, 1);
        if (got < 0 || std::uint64_t(got) != bytes)
            in.fail(fmt::format("{}: blosc block of {} bytes does not decompress to {} bytes", what, n, bytes));
        return;
    }
    uLongf got = uLongf(bytes);
    const int rc = ::uncompress(reinterpret_cast<Bytef*>(out), &got, reinterpret_cast<const Bytef*>(packed.data()),
                                uLong(n));
    if (rc != Z_OK || got != bytes)
        in.fail(fmt::format("{}: zip block of {} bytes does not inflate to {} bytes (zlib: {})", what, n, bytes,
                            rc == Z_OK ? "short" : zError(rc)));
}

}  // namespace vdbmarch::vdbfile
