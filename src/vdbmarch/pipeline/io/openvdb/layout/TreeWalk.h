#pragma once
/// @file TreeWalk.h
/// The layout pre-read's walk of one grid's tree (VdbLayout.h): the value layout of the
/// tree types OpenVDB registers, and the topology and buffers of
/// RootNode<InternalNode<InternalNode<LeafNode, 3>, 4>, 5> checked as OpenVDB 10's
/// tree::RootNode, InternalNode and LeafNode read them.
#include <Imath/half.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"
#include "vdbmarch/pipeline/io/openvdb/layout/VdbReader.h"

namespace vdbmarch::vdbfile {

/// Value layout of the tree types OpenVDB registers (openvdb.h GridTypes).
struct TreeKind {
    enum Leaf { Regular, Bool, Mask };
    std::uint32_t valueBytes = 0;  ///< sizeof(ValueType)
    std::uint32_t halfBytes = 0;   ///< stored size when saved as half (0: never half)
    Leaf leaf = Regular;
    bool boolValues = false;       ///< values are C++ bool (must be 0 or 1)
    bool floating = false;         ///< float or double values (their statistics can be decoded)
};

inline bool treeKind(const std::string& type, TreeKind& k) {
    static const std::map<std::string, TreeKind> kinds = {
        {"Tree_float_5_4_3", {4, 2, TreeKind::Regular, false, true}},
        {"Tree_double_5_4_3", {8, 2, TreeKind::Regular, false, true}},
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

inline std::uint64_t popcount(const std::vector<std::uint64_t>& words) {
    std::uint64_t n = 0;
    for (auto w : words) n += std::uint64_t(__builtin_popcountll(w));
    return n;
}

/// Walks one grid's tree (RootNode<InternalNode<InternalNode<LeafNode,4>,5>>) exactly
/// as OpenVDB reads it: topology in file order, then buffers in the root table's order.
class TreeWalk {
public:
    /// `decode`: also decode a float or double tree's active values into out.values.
    TreeWalk(Reader& in, const TreeKind& kind, bool half, std::uint32_t compression, VdbGridLayout& out,
             bool decode = false)
        : mIn(in), mKind(kind), mHalf(half && kind.halfBytes > 0), mCompression(compression), mOut(out),
          mDecode(decode && kind.floating) {
        mOut.valuesDecoded = mDecode;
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
            const double value = readValue("root tile value");
            const auto active = mIn.get<std::uint8_t>("root tile state");
            if (active > 1) mIn.fail(fmt::format("root tile at ({}, {}, {}) has state byte {}", key.x, key.y, key.z, active));
            if (active) {
                addActiveBox(key, 4096);
                if (mDecode) mOut.values.add(value, std::uint64_t(4096) * 4096 * 4096);
            }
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
    /// One value at full precision (RootNode writes them so); its number when decoding.
    double readValue(const char* what) {
        if (mKind.boolValues) {
            if (mIn.get<std::uint8_t>(what) > 1) mIn.fail(fmt::format("{} is not a bool", what));
        } else if (mDecode) {
            return mKind.valueBytes == 4 ? double(mIn.get<float>(what)) : mIn.get<double>(what);
        } else {
            mIn.skip(mKind.valueBytes, what);
        }
        return 0.0;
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

    /// Origin of slot `i` of an internal node at `origin` with `dim`³ slots of 2^childLog2
    /// voxels (InternalNode::offsetToLocalCoord: x major, z minor).
    static Coord3 slotOrigin(const Coord3& origin, int i, int dim, int childLog2) {
        return {origin.x + ((i / (dim * dim)) << childLog2), origin.y + (((i / dim) % dim) << childLog2),
                origin.z + ((i % dim) << childLog2)};
    }

    /// Grows the active bounds by the inclusive box [lo, hi]; call it before adding the
    /// box's voxels (activeVoxels == 0 marks the first box).
    void addActiveBounds(const Coord3& lo, const Coord3& hi) {
        const std::int32_t l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
        for (int a = 0; a < 3; ++a) {
            if (mOut.activeVoxels == 0 || l[a] < mOut.activeMin[a]) mOut.activeMin[a] = l[a];
            if (mOut.activeVoxels == 0 || h[a] > mOut.activeMax[a]) mOut.activeMax[a] = h[a];
        }
    }

    /// An active tile: a cube of `size` voxels at `origin`.
    void addActiveBox(const Coord3& origin, std::int32_t size) {
        addActiveBounds(origin, {origin.x + size - 1, origin.y + size - 1, origin.z + size - 1});
        mOut.activeVoxels += std::uint64_t(size) * std::uint64_t(size) * std::uint64_t(size);
    }

    /// The active voxels of a leaf's value mask. Bit i is voxel (i >> 6, (i >> 3) & 7, i & 7):
    /// word w holds x = w, byte b of a word y = b, bit k of a byte z = k, so the bounds come
    /// from which words, bytes and bits are set anywhere (O(1) per word, not per voxel: the
    /// pre-read runs before every render).
    void addActiveLeaf(const Coord3& origin, const std::uint64_t (&valueMask)[8]) {
        std::uint64_t count = 0, anyX = 0;
        int xLo = 8, xHi = -1;
        for (int w = 0; w < 8; ++w) {
            if (!valueMask[w]) continue;
            count += std::uint64_t(__builtin_popcountll(valueMask[w]));
            xLo = std::min(xLo, w);
            xHi = w;
            anyX |= valueMask[w];
        }
        if (!count) return;
        int yLo = 8, yHi = -1;
        unsigned zBits = 0;
        for (int y = 0; y < 8; ++y) {
            const unsigned row = unsigned(anyX >> (8 * y)) & 0xffu;
            if (!row) continue;
            yLo = std::min(yLo, y);
            yHi = y;
            zBits |= row;
        }
        const int zLo = __builtin_ctz(zBits), zHi = 31 - __builtin_clz(zBits);
        addActiveBounds({origin.x + xLo, origin.y + yLo, origin.z + zLo}, {origin.x + xHi, origin.y + yHi, origin.z + zHi});
        mOut.activeVoxels += count;
    }

    /// The active tiles of an internal node: value-mask bits (never also child bits).
    void addActiveTiles(const Coord3& origin, int dim, int childLog2, const std::vector<std::uint64_t>& valueMask) {
        for (std::size_t w = 0; w < valueMask.size(); ++w) {
            for (std::uint64_t bits = valueMask[w]; bits; bits &= bits - 1) {
                const int i = int(w * 64) + __builtin_ctzll(bits);
                addActiveBox(slotOrigin(origin, i, dim, childLog2), 1 << childLog2);
            }
        }
    }

    /// io::readCompressedValues for `count` values under `valueMask`; when decoding, the
    /// active ones are added to the statistics, each standing for `voxels` voxels.
    void compressedValues(std::uint64_t count, const std::uint64_t* valueMask, std::uint64_t activeCount,
                          std::size_t maskBytes, std::uint64_t voxels, const char* what) {
        const bool maskCompressed = mCompression & kCompressMask;
        const auto meta = mIn.get<std::uint8_t>(what);
        if (meta > 6) mIn.fail(fmt::format("{}: compression header {} (0..6 expected)", what, meta));
        if (meta == 2 || meta == 4 || meta == 5) readValue(what);  // one inactive value
        if (meta == 5) readValue(what);                            // a second one
        if (meta == 3 || meta == 4 || meta == 5) mIn.skip(maskBytes, what);  // selection mask
        const std::uint64_t stored = (maskCompressed && meta != 6) ? activeCount : count;
        if (mDecode) return decodeValues(count, valueMask, stored, voxels, what);
        if (mHalf) {
            if (stored == 0) return;  // HalfReader reads nothing for no values
            skipDataChunk(mIn, mCompression, stored * mKind.halfBytes, what);
        } else {
            skipDataChunk(mIn, mCompression, stored * mKind.valueBytes, what);
        }
    }

    /// The stored values read and their active ones added: either exactly the active
    /// values in order (mask compression) or all `count`, of which the mask's are active.
    void decodeValues(std::uint64_t count, const std::uint64_t* valueMask, std::uint64_t stored, std::uint64_t voxels,
                      const char* what) {
        if (stored == 0 && mHalf) return;  // HalfReader reads nothing for no values
        const std::uint64_t width = mHalf ? mKind.halfBytes : mKind.valueBytes;
        mRaw.resize(std::size_t(stored * width));
        readDataChunk(mIn, mCompression, stored * width, what, mRaw.data());
        auto valueAt = [&](std::uint64_t i) {
            const char* p = mRaw.data() + i * width;
            if (width == 2) {
                imath_half_bits_t h;
                std::memcpy(&h, p, 2);
                return double(imath_half_to_float(h));
            }
            if (width == 4) {
                float f;
                std::memcpy(&f, p, 4);
                return double(f);
            }
            double d;
            std::memcpy(&d, p, 8);
            return d;
        };
        if (stored != count) {
            for (std::uint64_t i = 0; i < stored; ++i) mOut.values.add(valueAt(i), voxels);
            return;
        }
        for (std::uint64_t w = 0; w < count / 64; ++w)
            for (std::uint64_t bits = valueMask[w]; bits; bits &= bits - 1)
                mOut.values.add(valueAt(w * 64 + std::uint64_t(__builtin_ctzll(bits))), voxels);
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
        // Tiles of a level-2 node are 128³ voxels, of a level-1 node 8³.
        compressedValues(numValues, valueMask.data(), popcount(valueMask), maskBytes,
                         log2 == 5 ? std::uint64_t(128) * 128 * 128 : 512, what);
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
        addActiveTiles(origin, dim, childLog2, valueMask);
        for (std::size_t w = 0; w < childMask.size(); ++w) {
            for (std::uint64_t bits = childMask[w]; bits; bits &= bits - 1) {
                const int i = int(w * 64) + __builtin_ctzll(bits);
                const Coord3 child = slotOrigin(origin, i, dim, childLog2);
                if (log2 == 5) {
                    internalTopology(4, child, leaves);
                } else {
                    // LeafNode<T>::readTopology: the value mask (a mask leaf: its buffer).
                    std::uint64_t valueMask[8];
                    mIn.bytes(valueMask, sizeof valueMask, "leaf topology");
                    addActiveLeaf(child, valueMask);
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
        compressedValues(512, valueMask.data(), popcount(valueMask), 64, 1, "leaf values");
    }

    Reader& mIn;
    TreeKind mKind;
    bool mHalf;
    std::uint32_t mCompression;
    VdbGridLayout& mOut;
    bool mDecode;
    std::vector<char> mRaw;  ///< one node's stored values, when decoding
    std::uint64_t mInternal5Bytes = 0, mInternal4Bytes = 0, mLeafBytes = 0;
    std::map<Coord3, std::vector<Coord3>> mChildren;  ///< root children and their leaves, DFS order
};

}  // namespace vdbmarch::vdbfile
