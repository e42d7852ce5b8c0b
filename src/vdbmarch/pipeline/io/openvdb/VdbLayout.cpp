#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <fmt/format.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <tuple>

#include "vdbmarch/core/Error.h"

// The format constants below are those of OpenVDB 10's io::Archive, GridDescriptor,
// MetaMap, math::Transform, tree::RootNode/InternalNode/LeafNode and io/Compression.h.
// This file deliberately includes no OpenVDB header: it is built into the fuzz target
// on its own, and it must not depend on what it guards against.

namespace vdbmarch {

namespace {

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
    void copy(std::uint64_t pos, char* out, std::size_t n) override {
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

private:
    void fill(std::uint64_t pos) {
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
std::uint32_t fixedMetadataSize(const std::string& type) {
    static const std::map<std::string, std::uint32_t> sizes = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8},  {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24},  {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}, {"ptidx32", 4}, {"ptidx64", 8},
        {"ptdataidx32", 4}, {"ptdataidx64", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

/// A blosc 1.x header: 16 bytes, nbytes at 4, cbytes at 12 (little endian).
/// `padded`: OpenVDB's stream compression pads arrays of up to 128 bytes to 128.
void checkBloscHeader(Reader& in, std::uint64_t chunkBytes, std::uint64_t expectBytes, const char* what,
                      bool padded = false) {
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

/// io::readData's chunk: a blosc or zip block with an int64 size prefix (negative or
/// zero: that many raw bytes follow), or raw bytes.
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

/// Value layout of the tree types OpenVDB registers (openvdb.h GridTypes).
struct TreeKind {
    enum Leaf { Regular, Bool, Mask };
    std::uint32_t valueBytes = 0;  ///< sizeof(ValueType)
    std::uint32_t halfBytes = 0;   ///< stored size when saved as half (0: never half)
    Leaf leaf = Regular;
    bool boolValues = false;       ///< values are C++ bool (must be 0 or 1)
};

bool treeKind(const std::string& type, TreeKind& k) {
    static const std::map<std::string, TreeKind> kinds = {
        {"Tree_float_5_4_3", {4, 2, TreeKind::Regular, false}},  {"Tree_double_5_4_3", {8, 2, TreeKind::Regular, false}},
        {"Tree_int32_5_4_3", {4, 0, TreeKind::Regular, false}},  {"Tree_int64_5_4_3", {8, 0, TreeKind::Regular, false}},
        {"Tree_vec3i_5_4_3", {12, 0, TreeKind::Regular, false}}, {"Tree_vec3s_5_4_3", {12, 6, TreeKind::Regular, false}},
        {"Tree_vec3d_5_4_3", {24, 6, TreeKind::Regular, false}}, {"Tree_bool_5_4_3", {1, 0, TreeKind::Bool, true}},
        {"Tree_mask_5_4_3", {1, 0, TreeKind::Mask, true}}};
    const auto it = kinds.find(type);
    if (it == kinds.end()) return false;
    k = it->second;
    return true;
}

struct Coord3 {
    std::int32_t x, y, z;
    bool operator<(const Coord3& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
    bool operator==(const Coord3& o) const { return x == o.x && y == o.y && z == o.z; }
};

std::uint64_t popcount(const std::vector<std::uint64_t>& words) {
    std::uint64_t n = 0;
    for (auto w : words) n += std::uint64_t(__builtin_popcountll(w));
    return n;
}

/// Walks one grid's tree (RootNode<InternalNode<InternalNode<LeafNode,4>,5>>) exactly
/// as OpenVDB reads it: topology in file order, then buffers in the root table's order.
class TreeWalk {
public:
    TreeWalk(Reader& in, const TreeKind& kind, bool half, std::uint32_t compression, VdbGridLayout& out)
        : mIn(in), mKind(kind), mHalf(half && kind.halfBytes > 0), mCompression(compression), mOut(out) {
        const std::uint64_t slot = 8 + kind.valueBytes;  // NodeUnion: a pointer or a value
        mInternal5Bytes = 32768 * slot + 2 * 4096 + 128;
        mInternal4Bytes = 4096 * slot + 2 * 512 + 128;
        mLeafBytes = kind.leaf == TreeKind::Regular ? 512 * kind.valueBytes + 64 + 128 : 64 + 64 + 128;
    }

    void topology() {
        if (mIn.get<std::int32_t>("tree buffer count") != 1)
            mIn.fail("tree buffer count is not 1 (multi-buffer trees are not supported)");
        readValue("root background");
        const auto numTiles = mIn.get<std::uint32_t>("root tile count");
        const auto numChildren = mIn.get<std::uint32_t>("root child count");
        const std::uint64_t tileBytes = 12 + mKind.valueBytes + 1;
        if (std::uint64_t(numTiles) * tileBytes > mIn.remaining())
            mIn.fail(fmt::format("root tile count {} needs {} bytes, {} left", numTiles,
                                 std::uint64_t(numTiles) * tileBytes, mIn.remaining()));
        // A child's topology is at least its origin, two 4 KiB masks and a 1-byte header.
        const std::uint64_t childMin = 12 + 2 * 4096 + 1;
        if (std::uint64_t(numChildren) * childMin > mIn.remaining())
            mIn.fail(fmt::format("root child count {} needs at least {} bytes, {} left", numChildren,
                                 std::uint64_t(numChildren) * childMin, mIn.remaining()));
        std::set<Coord3> keys;
        for (std::uint32_t i = 0; i < numTiles; ++i) {
            const Coord3 key = rootKey("root tile origin", keys);
            readValue("root tile value");
            const auto active = mIn.get<std::uint8_t>("root tile state");
            if (active > 1) mIn.fail(fmt::format("root tile at ({}, {}, {}) has state byte {}", key.x, key.y, key.z, active));
        }
        for (std::uint32_t i = 0; i < numChildren; ++i) {
            const Coord3 key = rootKey("root child origin", keys);
            auto& leaves = mChildren[key];
            internalTopology(5, key, leaves);
        }
    }

    void buffers() {
        // RootNode::readBuffers visits children in its std::map order (sorted origins).
        for (const auto& [key, leaves] : mChildren)
            for (const Coord3& origin : leaves) leafBuffers(origin);
    }

private:
    void readValue(const char* what) {
        if (mKind.boolValues) {
            if (mIn.get<std::uint8_t>(what) > 1) mIn.fail(fmt::format("{} is not a bool", what));
        } else {
            mIn.skip(mKind.valueBytes, what);
        }
    }

    Coord3 rootKey(const char* what, std::set<Coord3>& keys) {
        std::int32_t v[3];
        mIn.bytes(v, sizeof v, what);
        const Coord3 key{v[0], v[1], v[2]};
        constexpr std::int32_t lim = VdbLayoutLimits::maxIndexCoord;
        for (std::int32_t c : v) {
            if ((c & 4095) != 0)
                mIn.fail(fmt::format("{} ({}, {}, {}) is not a multiple of 4096", what, v[0], v[1], v[2]));
            if (c < -lim || c > lim - 4096)
                mIn.fail(fmt::format("{} ({}, {}, {}) is outside the supported index range ±{}", what, v[0], v[1], v[2], lim));
        }
        if (!keys.insert(key).second) mIn.fail(fmt::format("{} ({}, {}, {}) appears twice", what, v[0], v[1], v[2]));
        return key;
    }

    std::vector<std::uint64_t> mask(std::size_t bytes, const char* what) {
        std::vector<std::uint64_t> words(bytes / 8);
        mIn.bytes(words.data(), bytes, what);
        return words;
    }

    void addMemory(std::uint64_t bytes) {
        mOut.memoryBytes += bytes;
    }

    /// io::readCompressedValues for `count` values under `valueMask`.
    void compressedValues(std::uint64_t count, std::uint64_t activeCount, std::size_t maskBytes, const char* what) {
        const bool maskCompressed = mCompression & kCompressMask;
        const auto meta = mIn.get<std::uint8_t>(what);
        if (meta > 6) mIn.fail(fmt::format("{}: compression header {} (0..6 expected)", what, meta));
        if (meta == 2 || meta == 4 || meta == 5) readValue(what);  // one inactive value
        if (meta == 5) readValue(what);                            // a second one
        if (meta == 3 || meta == 4 || meta == 5) mIn.skip(maskBytes, what);  // selection mask
        const std::uint64_t stored = (maskCompressed && meta != 6) ? activeCount : count;
        if (mHalf) {
            if (stored == 0) return;  // HalfReader reads nothing for no values
            skipDataChunk(mIn, mCompression, stored * mKind.halfBytes, what);
        } else {
            skipDataChunk(mIn, mCompression, stored * mKind.valueBytes, what);
        }
    }

    void internalTopology(int log2, const Coord3& origin, std::vector<Coord3>& leaves) {
        const std::size_t maskBytes = log2 == 5 ? 4096 : 512;
        const std::uint64_t numValues = log2 == 5 ? 32768 : 4096;
        const char* what = log2 == 5 ? "internal node (level 2)" : "internal node (level 1)";
        const auto childMask = mask(maskBytes, what);
        const auto valueMask = mask(maskBytes, what);
        for (std::size_t w = 0; w < childMask.size(); ++w)
            if (childMask[w] & valueMask[w])
                mIn.fail(fmt::format("{} at ({}, {}, {}): a slot is both a child and an active tile", what, origin.x,
                                     origin.y, origin.z));
        compressedValues(numValues, popcount(valueMask), maskBytes, what);
        ++mOut.internalCount;
        addMemory(log2 == 5 ? mInternal5Bytes : mInternal4Bytes);

        const std::uint64_t children = popcount(childMask);
        // Each child's topology needs at least its masks and (for internal nodes) a header.
        const std::uint64_t childMin = log2 == 5 ? 2 * 512 + 1 : 64;
        if (children * childMin > mIn.remaining())
            mIn.fail(fmt::format("{} at ({}, {}, {}) has {} children that need at least {} bytes, {} left", what, origin.x,
                                 origin.y, origin.z, children, children * childMin, mIn.remaining()));
        const int childLog2 = log2 == 5 ? 7 : 3;  // child node sizes: 128 and 8 voxels
        const int dim = log2 == 5 ? 32 : 16;
        for (std::size_t w = 0; w < childMask.size(); ++w) {
            for (std::uint64_t bits = childMask[w]; bits; bits &= bits - 1) {
                const int i = int(w * 64) + __builtin_ctzll(bits);
                const Coord3 child{origin.x + ((i / (dim * dim)) << childLog2), origin.y + (((i / dim) % dim) << childLog2),
                                   origin.z + ((i % dim) << childLog2)};
                if (log2 == 5) {
                    internalTopology(4, child, leaves);
                } else {
                    // LeafNode<T>::readTopology: the value mask (a mask leaf: its buffer).
                    mIn.skip(64, "leaf topology");
                    leaves.push_back(child);
                    ++mOut.leafCount;
                    addMemory(mLeafBytes);
                }
            }
        }
    }

    void leafBuffers(const Coord3& origin) {
        const auto valueMask = mask(64, "leaf value mask");
        if (mKind.leaf != TreeKind::Regular) {
            std::int32_t o[3];
            mIn.bytes(o, sizeof o, "leaf origin");
            if (!(Coord3{o[0], o[1], o[2]} == origin))
                mIn.fail(fmt::format("leaf origin ({}, {}, {}) where the topology puts ({}, {}, {})", o[0], o[1], o[2],
                                     origin.x, origin.y, origin.z));
            if (mKind.leaf == TreeKind::Bool) mIn.skip(64, "leaf values");  // bool values as a bit mask
            return;
        }
        compressedValues(512, popcount(valueMask), 64, "leaf values");
    }

    Reader& mIn;
    TreeKind mKind;
    bool mHalf;
    std::uint32_t mCompression;
    VdbGridLayout& mOut;
    std::uint64_t mInternal5Bytes = 0, mInternal4Bytes = 0, mLeafBytes = 0;
    std::map<Coord3, std::vector<Coord3>> mChildren;  ///< root children and their leaves, DFS order
};

/// MetaMap::readMeta: a count, then (name, type name, size, value) per item.
void metadata(Reader& in, const char* where) {
    const auto count = in.get<std::uint32_t>("metadata count");
    if (count > VdbLayoutLimits::maxMetadataItems || std::uint64_t(count) * 12 > in.remaining())
        in.fail(fmt::format("{} metadata count {} (at most {}, and 12 bytes each)", where, count,
                            VdbLayoutLimits::maxMetadataItems));
    for (std::uint32_t i = 0; i < count; ++i) {
        in.string("metadata name");
        const std::string type = in.string("metadata type name");
        const auto size = in.get<std::uint32_t>("metadata size");
        in.need(size, "metadata value");
        const std::uint64_t start = in.pos();
        if (const std::uint32_t fixed = fixedMetadataSize(type); fixed > 0) {
            if (size != fixed)
                in.fail(fmt::format("metadata of type {} declares {} bytes, its type has {}", singleLine(type, 40), size, fixed));
            if (type == "bool" && in.get<std::uint8_t>("metadata value") > 1) in.fail("bool metadata is not 0 or 1");
        } else if (type == "__delayedload" && size > 0) {
            // io::DelayedLoadMetadata: count, then a mask array and a size array, each
            // either blosc-compressed (uint32 byte count > 0) or raw.
            const auto n = in.get<std::uint32_t>("delayed-load metadata");
            for (int array = 0; array < 2; ++array) {
                const std::uint64_t elem = array == 0 ? 1 : 8;
                const auto bytes = in.get<std::uint32_t>("delayed-load metadata");
                if (array == 1 && bytes == 0xffffffffu) break;  // no size array
                if (bytes > 0) {
                    in.need(bytes, "delayed-load metadata");
                    checkBloscHeader(in, bytes, n * elem, "delayed-load metadata", /*padded=*/true);
                    in.skip(bytes, "delayed-load metadata");
                } else {
                    in.skip(n * elem, "delayed-load metadata");
                }
            }
            if (in.pos() - start > size) in.fail("delayed-load metadata is longer than its declared size");
        }
        in.seek(start);
        in.skip(size, "metadata value");
    }
}

/// The scale maps store derived fields beside the scale (voxel size, inverse, ...) and
/// OpenVDB uses each of them somewhere: they must agree with the scale. An affine map's
/// last column must be (0, 0, 0, 1).
void checkMapFields(Reader& in, const std::string& type, const double* d) {
    auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b)); };
    const int n = type == "TranslationMap" ? 3 : type == "AffineMap" || type == "UnitaryMap" ? 16
                : type.find("Translate") != std::string::npos ? 18 : 15;
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(d[i])) in.fail(fmt::format("{} field {} is not finite", type, i));
    if (n == 16) {
        if (d[3] != 0 || d[7] != 0 || d[11] != 0 || d[15] != 1)
            in.fail(fmt::format("{} is not affine (last column {:g}, {:g}, {:g}, {:g})", type, d[3], d[7], d[11], d[15]));
        return;
    }
    if (n == 3) return;
    const double* s = d + (n == 18 ? 3 : 0);  // scale, voxel size, 1/scale, 1/scale², 1/(2·scale)
    for (int a = 0; a < 3; ++a) {
        const bool ok = s[a] != 0 && near(s[3 + a], std::abs(s[a])) && near(s[6 + a], 1 / s[a]) &&
                        near(s[9 + a], 1 / (s[a] * s[a])) && near(s[12 + a], 1 / (2 * s[a]));
        if (!ok) in.fail(fmt::format("{} fields disagree on axis {} (scale {:g}, voxel size {:g}, inverse {:g})", type, a,
                                     s[a], s[3 + a], s[6 + a]));
    }
    if (type.rfind("Uniform", 0) == 0 && !(near(s[0], s[1]) && near(s[0], s[2])))
        in.fail(fmt::format("{} has unequal scales ({:g}, {:g}, {:g})", type, s[0], s[1], s[2]));
}

/// math::Transform::read: the map type name, then the map's own fields.
void transform(Reader& in, bool nested = false) {
    static const std::map<std::string, std::uint64_t> mapBytes = {
        {"AffineMap", 128},          {"UnitaryMap", 128},       {"ScaleMap", 120},
        {"UniformScaleMap", 120},    {"TranslationMap", 24},    {"ScaleTranslateMap", 144},
        {"UniformScaleTranslateMap", 144}};
    const std::string type = in.string("transform map type", 64);
    if (const auto it = mapBytes.find(type); it != mapBytes.end()) {
        double d[18];
        in.bytes(d, it->second, "transform");
        checkMapFields(in, type, d);
    } else if (type == "NonlinearFrustumMap" && !nested) {
        in.skip(48 + 8 + 8, "frustum transform");
        transform(in, true);  // its linear part
    } else {
        in.fail(fmt::format("unknown transform map type '{}'", singleLine(type, 64)));
    }
}

/// The 36-character UUID that OpenVDB reads with operator>> (which would skip spaces
/// and misread anything else).
void uuid(Reader& in) {
    char u[36];
    in.bytes(u, sizeof u, "file UUID");
    for (int i = 0; i < 36; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? u[i] != '-' : !std::isxdigit(static_cast<unsigned char>(u[i]))) in.fail("malformed file UUID");
    }
}

VdbLayout walk(Reader& in) {
    VdbLayout layout;
    layout.fileBytes = in.size();
    const std::string& path = in.path();
    // io::Archive::readHeader (formats 222 and later).
    if (in.size() < 8 || in.get<std::int64_t>("magic number") != kMagic)
        throw inputError(fmt::format("{}: not a VDB file (bad magic number)", path));
    layout.fileVersion = in.get<std::uint32_t>("file version");
    if (layout.fileVersion > kNewestVersion)
        throw inputError(fmt::format("{}: VDB file format {} is newer than this OpenVDB reads ({})", path,
                                     layout.fileVersion, kNewestVersion));
    if (layout.fileVersion < kOldestVersion)
        throw inputError(fmt::format("{}: VDB file format {} is not supported (formats {}..{}, OpenVDB 1.1 and later)",
                                     path, layout.fileVersion, kOldestVersion, kNewestVersion));
    in.skip(8, "library version");
    layout.hasGridOffsets = in.get<std::uint8_t>("grid offset flag") != 0;
    uuid(in);
    in.setContext("file metadata: ");
    metadata(in, "file");
    in.setContext("");
    const auto gridCount = in.get<std::int32_t>("grid count");
    // A grid needs at least a descriptor (3 strings, 3 positions) and a stream.
    if (gridCount < 0 || std::uint32_t(gridCount) > VdbLayoutLimits::maxGrids ||
        std::uint64_t(gridCount) * 36 > in.remaining())
        throw inputError(fmt::format("{}: corrupt VDB file: grid count {}", path, gridCount));

    std::set<std::string> uniqueNames;
    for (std::int32_t g = 0; g < gridCount; ++g) {
        in.setContext(fmt::format("grid descriptor {}: ", g));
        VdbGridLayout grid;
        grid.uniqueName = in.string("grid name");
        grid.name = grid.uniqueName.substr(0, grid.uniqueName.find('\x1e'));  // GridDescriptor::stripSuffix
        grid.treeType = in.string("grid type", 256);
        const std::size_t suffix = sizeof(kHalfSuffix) - 1;
        if (grid.treeType.size() >= suffix && grid.treeType.compare(grid.treeType.size() - suffix, suffix, kHalfSuffix) == 0) {
            grid.halfFloat = true;
            grid.treeType.resize(grid.treeType.size() - suffix);
        }
        std::string parent;
        if (layout.fileVersion >= kGridInstancing) parent = in.string("instance parent name");
        grid.instance = !parent.empty();
        const auto gridPos = in.get<std::int64_t>("grid position");
        const auto blockPos = in.get<std::int64_t>("grid block position");
        const auto endPos = in.get<std::int64_t>("grid end position");
        const std::uint64_t streamStart = in.pos();
        const std::string label = singleLine(grid.name.empty() ? std::string("\"\"") : grid.name, 80);
        if (layout.hasGridOffsets) {
            // Archive::writeGrid puts the stream right after the descriptor, then the
            // buffers at blockPos, then the next descriptor at endPos.
            // (An instance has no buffers: its block position is not written.)
            const bool blocksOk = grid.instance || (gridPos <= blockPos && blockPos <= endPos);
            if (!(std::uint64_t(gridPos) == streamStart && blocksOk && gridPos <= endPos && std::uint64_t(endPos) <= in.size()))
                throw inputError(fmt::format("{}: truncated or corrupt VDB file: grid '{}' spans bytes {}..{} of {} "
                                             "(its descriptor ends at {})",
                                             path, label, gridPos, endPos, in.size(), streamStart));
        }
        if (!uniqueNames.insert(grid.uniqueName).second)
            throw inputError(fmt::format("{}: corrupt VDB file: grid name '{}' appears twice", path,
                                         singleLine(grid.uniqueName, 80)));
        if (grid.instance && (parent == grid.uniqueName || !uniqueNames.count(parent)))
            throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' is an instance of '{}', which does not precede it",
                                         path, label, singleLine(parent, 80)));

        // io::Archive::readGrid: compression, metadata, transform, topology, buffers.
        in.setContext(fmt::format("grid '{}': ", label));
        const auto compression = in.get<std::uint32_t>("grid compression flags");
        if (compression & ~(kCompressZip | kCompressMask | kCompressBlosc))
            in.fail(fmt::format("unknown compression flags 0x{:x}", compression));
        metadata(in, "grid");
        transform(in);
        TreeKind kind;
        if (!grid.instance && treeKind(grid.treeType, kind)) {
            TreeWalk tree(in, kind, grid.halfFloat, compression, grid);
            tree.topology();
            if (layout.hasGridOffsets && in.pos() != std::uint64_t(blockPos))
                in.fail(fmt::format("topology ends at byte {}, the descriptor puts the buffers at {}", in.pos(), blockPos));
            tree.buffers();
            if (layout.hasGridOffsets && in.pos() != std::uint64_t(endPos))
                in.fail(fmt::format("buffers end at byte {}, the descriptor says the grid ends at {}", in.pos(), endPos));
            grid.treeChecked = true;
        } else if (grid.instance) {
            if (layout.hasGridOffsets && in.pos() != std::uint64_t(endPos))
                in.fail(fmt::format("instance ends at byte {}, the descriptor says {}", in.pos(), endPos));
        } else if (!layout.hasGridOffsets) {
            // A stream-written file is read front to back: an unknown layout ends the walk.
            in.fail(fmt::format("tree type '{}' cannot be checked in a stream-written file", singleLine(grid.treeType, 64)));
        }
        grid.streamStart = streamStart;
        grid.streamBytes = (layout.hasGridOffsets ? std::uint64_t(endPos) : in.pos()) - streamStart;
        if (layout.hasGridOffsets) in.seek(std::uint64_t(endPos));
        in.setContext("");
        layout.gridNames.push_back(grid.name);
        layout.grids.push_back(std::move(grid));
    }
    // Instances share their parent's tree.
    for (auto& g : layout.grids) {
        if (!g.instance) continue;
        for (const auto& p : layout.grids)
            if (!p.instance && p.treeChecked) {
                // The parent is found by unique name; the bound is that of the largest tree.
                g.memoryBytes = std::max(g.memoryBytes, p.memoryBytes);
            }
    }
    return layout;
}

}  // namespace

std::uint64_t VdbLayout::gridMemoryBound(std::size_t i) const {
    const VdbGridLayout& g = grids.at(i);
    if (g.treeChecked || (g.instance && g.memoryBytes > 0)) return g.memoryBytes;
    // Unknown tree layouts (point grids): a generous multiple of the stream's size.
    return 64 * std::max<std::uint64_t>(g.streamBytes, 1 << 20);
}

VdbLayout readVdbLayout(const std::string& path) {
    if (path.find('\0') != std::string::npos)
        throw inputError(fmt::format("{}: the path contains a NUL byte", singleLine(path)));
    // Through the file guard: a FIFO, a device or a directory is refused, never waited on.
    GuardedInput file(path);
    if (!file.ok()) throw inputError(fmt::format("{}: {}", shownPath(path), file.problem()));
    FileSource src(path, file.fd(), file.size());
    Reader in(path, src, file.size());
    return walk(in);
}

VdbLayout checkVdbBytes(const std::string& name, const void* data, std::size_t size) {
    MemorySource src(static_cast<const char*>(data));
    Reader in(name, src, size);
    return walk(in);
}

}  // namespace vdbmarch
