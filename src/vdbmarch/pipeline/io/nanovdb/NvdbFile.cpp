#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"

#include <blosc.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/IO.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"

namespace vdbmarch {

namespace {

namespace nio = nanovdb::io;

constexpr std::uint32_t kMaxNameBytes = 1u << 16;
constexpr std::size_t kMaxGrids = 1u << 16;
// NanoVDB's BLOSC chunks: the codec writes a grid in pieces of at most 1 GiB.
constexpr std::uint64_t kBloscChunk = std::uint64_t(1) << 30;

std::string typeName(nanovdb::GridType t) {
    switch (t) {
        case nanovdb::GridType::Float: return "float";
        case nanovdb::GridType::Double: return "double";
        case nanovdb::GridType::Fp4: return "fp4";
        case nanovdb::GridType::Fp8: return "fp8";
        case nanovdb::GridType::Fp16: return "fp16";
        case nanovdb::GridType::FpN: return "fpN";
        default: return std::uint32_t(t) < std::uint32_t(nanovdb::GridType::End) ? nanovdb::toStr(t) : "unknown";
    }
}

std::string className(nanovdb::GridClass c) {
    switch (c) {
        case nanovdb::GridClass::LevelSet: return "level set";
        case nanovdb::GridClass::FogVolume: return "fog volume";
        case nanovdb::GridClass::Staggered: return "staggered";
        default: return std::uint32_t(c) < std::uint32_t(nanovdb::GridClass::End) ? nanovdb::toStr(c) : "unknown";
    }
}

Error corrupt(const std::string& path, const std::string& what) {
    return inputError(fmt::format("{}: corrupt NanoVDB file: {}", shownPath(path), what));
}

/// b ≤ size − a, without wrapping.
bool fits(std::uint64_t a, std::uint64_t b, std::uint64_t size) { return a <= size && b <= size - a; }

/// Every child offset of a tree lands on a node of the level below, inside the buffer:
/// the precondition of every NanoVDB accessor, checksum and iterator. "" when it holds.
template <class BuildT>
std::string treeProblem(const std::uint8_t* buf, std::uint64_t size) {
    using GridT = nanovdb::NanoGrid<BuildT>;
    using RootT = nanovdb::NanoRoot<BuildT>;
    using UpperT = nanovdb::NanoUpper<BuildT>;
    using LowerT = nanovdb::NanoLower<BuildT>;
    using LeafT = nanovdb::NanoLeaf<BuildT>;
    using TreeData = nanovdb::TreeData<3>;
    const std::uint64_t treeAt = sizeof(nanovdb::GridData);
    if (!fits(treeAt, sizeof(TreeData), size)) return "the buffer ends before its tree";
    const auto* grid = reinterpret_cast<const GridT*>(buf);
    const auto* td = reinterpret_cast<const TreeData*>(buf + treeAt);
    if (reinterpret_cast<const std::uint8_t*>(&grid->tree()) != buf + treeAt) return "unexpected tree layout";
    auto at = [&](std::uint64_t offset) { return treeAt + offset; };  // from the buffer's start
    // The root and its tiles.
    const std::uint64_t rootAt = at(td->mNodeOffset[3]);
    if (td->mNodeOffset[3] > size || !fits(rootAt, sizeof(RootT), size) || rootAt % NANOVDB_DATA_ALIGNMENT)
        return "its root node lies outside the buffer";
    const auto* root = reinterpret_cast<const RootT*>(buf + rootAt);
    const std::uint32_t tiles = root->tileCount();
    if (!fits(rootAt + sizeof(RootT), std::uint64_t(tiles) * sizeof(typename RootT::Tile), size))
        return fmt::format("its root's {} tiles run past the buffer", tiles);
    // Each level's nodes, contiguous from the tree's offset for it.
    struct Level {
        std::uint64_t begin = 0, count = 0, stride = 0;
        bool holds(std::uint64_t p) const { return p >= begin && (p - begin) % stride == 0 && (p - begin) / stride < count; }
    };
    auto level = [&](int l, std::uint64_t stride, Level& out) -> bool {
        out.count = td->mNodeCount[l];
        out.stride = stride;
        if (out.count == 0) return true;
        if (td->mNodeOffset[l] > size) return false;
        out.begin = at(td->mNodeOffset[l]);
        return out.begin % NANOVDB_DATA_ALIGNMENT == 0 && out.count <= size / stride &&
               fits(out.begin, out.count * stride, size);
    };
    Level upper, lower, leaves;
    if (!level(2, sizeof(UpperT), upper) || !level(1, sizeof(LowerT), lower))
        return "its internal nodes lie outside the buffer";
    // Quantised FpN leaves vary in size: walk them, keeping where each starts.
    std::set<std::uint64_t> leafStarts;
    if constexpr (std::is_same_v<BuildT, nanovdb::FpN>) {
        const std::uint64_t count = td->mNodeCount[0];
        if (count > 0) {
            if (td->mNodeOffset[0] > size) return "its leaves lie outside the buffer";
            std::uint64_t p = at(td->mNodeOffset[0]);
            for (std::uint64_t i = 0; i < count; ++i) {
                if (p % NANOVDB_DATA_ALIGNMENT || !fits(p, sizeof(LeafT), size)) return "its leaves run past the buffer";
                const auto* leaf = reinterpret_cast<const LeafT*>(buf + p);
                if ((leaf->data()->mFlags >> 5) > 4) return fmt::format("leaf {} has an unknown bit width", i);
                const std::uint64_t bytes = leaf->data()->memUsage();
                if (!fits(p, bytes, size)) return "its leaves run past the buffer";
                leafStarts.insert(p);
                p += bytes;
            }
        }
    } else if (!level(0, sizeof(LeafT), leaves)) {
        return "its leaves lie outside the buffer";
    }
    auto isLeaf = [&](std::uint64_t p) {
        if constexpr (std::is_same_v<BuildT, nanovdb::FpN>) return leafStarts.count(p) > 0;
        else return leaves.holds(p);
    };
    auto offsetOf = [&](const void* node, std::int64_t child, std::uint64_t& out) {
        const std::int64_t from = reinterpret_cast<const std::uint8_t*>(node) - buf;
        if ((child > 0 && std::uint64_t(child) > size) || (child < 0 && std::uint64_t(-(child + 1)) >= size)) return false;
        const std::int64_t p = from + child;
        if (p < 0) return false;
        out = std::uint64_t(p);
        return true;
    };
    for (std::uint32_t t = 0; t < tiles; ++t) {
        const auto* tile = root->data()->tile(t);
        std::uint64_t p;
        if (tile->isChild() && !(offsetOf(root, tile->child, p) && upper.holds(p)))
            return fmt::format("root tile {} points outside the upper nodes", t);
    }
    for (std::uint64_t i = 0; i < upper.count; ++i) {
        const auto* node = reinterpret_cast<const UpperT*>(buf + upper.begin + i * upper.stride);
        for (auto it = node->data()->mChildMask.beginOn(); it; ++it) {
            std::uint64_t p;
            if (!(offsetOf(node, node->data()->mTable[*it].child, p) && lower.holds(p)))
                return fmt::format("upper node {} points outside the lower nodes", i);
        }
    }
    for (std::uint64_t i = 0; i < lower.count; ++i) {
        const auto* node = reinterpret_cast<const LowerT*>(buf + lower.begin + i * lower.stride);
        for (auto it = node->data()->mChildMask.beginOn(); it; ++it) {
            std::uint64_t p;
            if (!(offsetOf(node, node->data()->mTable[*it].child, p) && isLeaf(p)))
                return fmt::format("lower node {} points outside the leaves", i);
        }
    }
    // Only now may NanoVDB read the tree: its checksum, in the mode the file recorded.
    if (!nanovdb::validateChecksum(*grid, nanovdb::GridChecksum(grid->checksum()).mode()))
        return "its checksum does not match its contents";
    return "";
}

std::string bufferProblem(const std::uint8_t* buf, const NvdbGridInfo& info) {
    if (info.gridBytes < sizeof(nanovdb::GridData)) return "the buffer is smaller than a grid header";
    const auto* g = reinterpret_cast<const nanovdb::GridData*>(buf);
    if (g->mMagic != NANOVDB_MAGIC_NUMBER) return "the buffer does not start with NanoVDB's magic number";
    if (g->mVersion.getMajor() != NANOVDB_MAJOR_VERSION_NUMBER)
        return fmt::format("version {} of the format (this build reads {})", g->mVersion.getMajor(),
                           NANOVDB_MAJOR_VERSION_NUMBER);
    if (g->mGridSize != info.gridBytes) return "its size disagrees with the file's metadata";
    if (std::uint32_t(g->mGridType) != info.gridType) return "its type disagrees with the file's metadata";
    switch (g->mGridType) {
        case nanovdb::GridType::Float: return treeProblem<float>(buf, info.gridBytes);
        case nanovdb::GridType::Double: return treeProblem<double>(buf, info.gridBytes);
        case nanovdb::GridType::Fp4: return treeProblem<nanovdb::Fp4>(buf, info.gridBytes);
        case nanovdb::GridType::Fp8: return treeProblem<nanovdb::Fp8>(buf, info.gridBytes);
        case nanovdb::GridType::Fp16: return treeProblem<nanovdb::Fp16>(buf, info.gridBytes);
        case nanovdb::GridType::FpN: return treeProblem<nanovdb::FpN>(buf, info.gridBytes);
        default: return "not a scalar grid";
    }
}

std::shared_ptr<std::uint8_t> alignedBuffer(std::uint64_t bytes) {
    const std::uint64_t rounded = (bytes + NANOVDB_DATA_ALIGNMENT - 1) / NANOVDB_DATA_ALIGNMENT * NANOVDB_DATA_ALIGNMENT;
    void* p = std::aligned_alloc(NANOVDB_DATA_ALIGNMENT, std::size_t(rounded));
    if (!p) throw std::bad_alloc();
    std::memset(p, 0, std::size_t(rounded));
    return std::shared_ptr<std::uint8_t>(static_cast<std::uint8_t*>(p), [](std::uint8_t* q) { std::free(q); });
}

/// Walks the blosc chunks of a grid's stored bytes (each an 8-byte size, then the chunk,
/// holding kBloscChunk bytes of the grid but the last): `visit(data, bytes, offset, size)`
/// for each, with its place and size in the grid; "" or what is wrong with the framing or
/// what `visit` returned.
template <class Visit>
std::string walkBloscChunks(const std::string& stored, std::uint64_t gridBytes, Visit visit) {
    std::uint64_t pos = 0, done = 0;
    while (done < gridBytes) {
        std::uint64_t n = 0;
        if (!fits(pos, sizeof(n), stored.size())) return "its blosc chunks are cut short";
        std::memcpy(&n, stored.data() + pos, sizeof(n));
        pos += sizeof(n);
        if (!fits(pos, n, stored.size())) return "a blosc chunk runs past the grid's bytes";
        const std::uint64_t chunk = std::min(gridBytes - done, kBloscChunk);
        if (std::string why = visit(stored.data() + pos, n, done, chunk); !why.empty()) return why;
        pos += n;
        done += chunk;
    }
    if (pos != stored.size()) return "bytes follow its last blosc chunk";
    return "";
}

/// The most a byte of compressed data expands to: deflate's limit (1032 : 1), above LZ4's
/// (255 : 1, what NanoVDB's blosc chunks hold) and blosclz's.
constexpr std::uint64_t kMaxExpansion = 1032;

/// Whether the stored bytes can hold the grid they claim, read off the codec's framing
/// before the grid's buffer is allocated, so that a few kilobytes cannot claim gigabytes
/// (found by the fuzz target): "" or what is wrong.
std::string expansionProblem(const std::string& stored, const NvdbGridInfo& info) {
    auto bound = [](std::uint64_t n) {
        const std::uint64_t most = saturatingMul(n, kMaxExpansion);
        return most > std::numeric_limits<std::uint64_t>::max() - 4096 ? most : most + 4096;
    };
    switch (nio::Codec(info.codecValue)) {
        case nio::Codec::ZIP:
            if (stored.size() >= 8 && info.gridBytes > bound(stored.size() - 8))
                return fmt::format("its {} zip bytes cannot expand to the {} bytes it claims", stored.size() - 8,
                                   info.gridBytes);
            return "";
        case nio::Codec::BLOSC:
            return walkBloscChunks(stored, info.gridBytes, [&](const char*, std::uint64_t n, std::uint64_t,
                                                               std::uint64_t chunk) -> std::string {
                if (chunk <= bound(n)) return "";
                return fmt::format("a blosc chunk of {} bytes cannot expand to the {} bytes it must hold", n, chunk);
            });
        default: return "";
    }
}

/// The grid's stored bytes decompressed into `out` (info.gridBytes); "" or what failed.
std::string decompress(const std::string& stored, const NvdbGridInfo& info, std::uint8_t* out) {
    switch (nio::Codec(info.codecValue)) {
        case nio::Codec::NONE:
            std::memcpy(out, stored.data(), stored.size());
            return "";
        case nio::Codec::ZIP: {
            std::uint64_t n = 0;
            if (stored.size() < sizeof(n)) return "its zip block is cut short";
            std::memcpy(&n, stored.data(), sizeof(n));
            if (n != stored.size() - sizeof(n)) return "its zip block's size disagrees with the file";
            uLongf got = uLongf(info.gridBytes);
            const int status = uncompress(out, &got, reinterpret_cast<const Bytef*>(stored.data() + sizeof(n)), uLong(n));
            if (status != Z_OK || got != info.gridBytes) return "its zip data do not decompress to the grid's size";
            return "";
        }
        case nio::Codec::BLOSC:
            return walkBloscChunks(stored, info.gridBytes, [&](const char* data, std::uint64_t n, std::uint64_t done,
                                                               std::uint64_t chunk) -> std::string {
                std::size_t nbytes = 0;
                if (blosc_cbuffer_validate(data, std::size_t(n), &nbytes) != 0 || nbytes != chunk ||
                    blosc_decompress_ctx(data, out + done, std::size_t(chunk), 1) != int(chunk))
                    return "a blosc chunk does not decompress to its size";
                return "";
            });
        default: return "an unknown codec";
    }
}

}  // namespace

bool NvdbGridInfo::scalar() const {
    switch (nanovdb::GridType(gridType)) {
        case nanovdb::GridType::Float: case nanovdb::GridType::Double: case nanovdb::GridType::Fp4:
        case nanovdb::GridType::Fp8: case nanovdb::GridType::Fp16: case nanovdb::GridType::FpN: return true;
        default: return false;
    }
}

bool isNvdbPath(const std::string& path) {
    const std::string ext = ".nvdb";
    if (path.size() < ext.size()) return false;
    std::string tail = path.substr(path.size() - ext.size());
    std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return tail == ext;
}

NvdbLayout readNvdbLayout(const std::string& path) {
    if (path.find('\0') != std::string::npos) throw inputError("the path contains a NUL byte");
    GuardedInput file(path);
    if (!file.ok()) throw inputError(fmt::format("{}: {}", shownPath(path), file.problem()));
    NvdbLayout layout;
    layout.fileBytes = file.size();
    const std::uint64_t size = file.size();
    if (size == 0) throw inputError(fmt::format("{}: empty file (0 bytes), not a NanoVDB file", shownPath(path)));
    std::uint64_t pos = 0;
    while (pos < size) {
        nio::Header header;
        if (!fits(pos, sizeof(header), size) || !file.readAt(pos, reinterpret_cast<char*>(&header), sizeof(header)))
            throw corrupt(path, fmt::format("truncated: a segment header at byte {} is cut short", pos));
        if (header.magic != NANOVDB_MAGIC_NUMBER) {
            if (pos == 0)
                throw inputError(fmt::format("{}: not a NanoVDB file (no NanoVDB magic number at its start)", shownPath(path)));
            throw corrupt(path, fmt::format("bytes at {} are not a segment header", pos));
        }
        if (header.version.getMajor() != NANOVDB_MAJOR_VERSION_NUMBER)
            throw inputError(fmt::format("{}: NanoVDB format version {} (this build reads version {})", shownPath(path),
                                         header.version.getMajor(), NANOVDB_MAJOR_VERSION_NUMBER));
        if (header.gridCount == 0) throw corrupt(path, fmt::format("a segment at byte {} holds no grids", pos));
        if (std::uint16_t(header.codec) >= std::uint16_t(nio::Codec::END))
            throw corrupt(path, fmt::format("a segment at byte {} names an unknown codec", pos));
        pos += sizeof(header);
        std::vector<NvdbGridInfo> segment;
        for (std::uint16_t g = 0; g < header.gridCount; ++g) {
            nio::MetaData m;
            if (!fits(pos, sizeof(m), size) || !file.readAt(pos, reinterpret_cast<char*>(&m), sizeof(m)))
                throw corrupt(path, fmt::format("truncated: grid {}'s metadata is cut short", layout.grids.size() + g));
            pos += sizeof(m);
            if (m.nameSize == 0 || m.nameSize > kMaxNameBytes || !fits(pos, m.nameSize, size))
                throw corrupt(path, fmt::format("grid {}'s name size {} is impossible", layout.grids.size() + g, m.nameSize));
            std::string name(m.nameSize, '\0');
            if (!file.readAt(pos, name.data(), m.nameSize)) throw corrupt(path, "truncated: a grid name is cut short");
            pos += m.nameSize;
            if (name.back() != '\0' || name.find('\0') != name.size() - 1)
                throw corrupt(path, fmt::format("grid {}'s name is not one NUL-terminated string", layout.grids.size() + g));
            name.pop_back();
            NvdbGridInfo info;
            info.name = name;
            info.gridType = std::uint32_t(m.gridType);
            info.gridClassValue = std::uint32_t(m.gridClass);
            info.type = typeName(m.gridType);
            info.gridClass = className(m.gridClass);
            info.codecValue = std::uint16_t(header.codec);
            info.codec = header.codec == nio::Codec::ZIP ? "zip" : header.codec == nio::Codec::BLOSC ? "blosc" : "none";
            info.voxels = m.voxelCount;
            for (int a = 0; a < 3; ++a) {
                info.indexLo[a] = m.indexBBox.min()[a];
                info.indexHi[a] = m.indexBBox.max()[a];
                info.voxelSize[a] = m.voxelSize[a];
                info.nodes[a] = m.nodeCount[a];
            }
            info.gridBytes = m.gridSize;
            info.fileBytes = m.fileSize;
            if (info.gridBytes < sizeof(nanovdb::GridData) + sizeof(nanovdb::TreeData<3>))
                throw corrupt(path, fmt::format("grid '{}' claims a buffer of {} bytes, smaller than a grid", name, m.gridSize));
            if (header.codec == nio::Codec::NONE && info.fileBytes != info.gridBytes)
                throw corrupt(path, fmt::format("grid '{}' is stored uncompressed in {} bytes but claims {}", name,
                                                info.fileBytes, info.gridBytes));
            segment.push_back(std::move(info));
        }
        // The grids' bytes follow the segment's metadata, in order.
        for (NvdbGridInfo& info : segment) {
            if (!fits(pos, info.fileBytes, size))
                throw corrupt(path, fmt::format("truncated: grid '{}' needs {} bytes at byte {} of a {}-byte file",
                                                info.name, info.fileBytes, pos, size));
            info.offset = pos;
            pos += info.fileBytes;
            layout.grids.push_back(std::move(info));
            if (layout.grids.size() > kMaxGrids) throw corrupt(path, "more than 65536 grids");
        }
    }
    return layout;
}

NvdbGrid readNvdbGrid(const std::string& path, const NvdbLayout& layout, std::size_t index) {
    const NvdbGridInfo& info = layout.grids.at(index);
    if (!info.scalar())
        throw inputError(fmt::format("{}: grid '{}' is a {} grid; vdbmarch renders float, double and quantised "
                                     "(fp4, fp8, fp16, fpN) grids", shownPath(path), info.name, info.type));
    if (!fitsMemoryBudget(info.gridBytes) || info.gridBytes > std::numeric_limits<std::size_t>::max() / 2)
        throw inputError(overBudgetMessage(fmt::format("{}: grid '{}'", shownPath(path), info.name), info.gridBytes));
    GuardedInput file(path);
    if (!file.ok()) throw inputError(fmt::format("{}: {}", shownPath(path), file.problem()));
    if (file.size() != layout.fileBytes) throw inputError(fmt::format("{}: the file changed while it was read", shownPath(path)));
    std::string stored(std::size_t(info.fileBytes), '\0');
    if (!file.readAt(info.offset, stored.data(), stored.size()))
        throw corrupt(path, fmt::format("grid '{}': {}", info.name, file.problem()));
    if (const std::string why = expansionProblem(stored, info); !why.empty())
        throw corrupt(path, fmt::format("grid '{}': {}", info.name, why));
    NvdbGrid out;
    out.info = info;
    out.bytes = alignedBuffer(info.gridBytes);
    std::string why = decompress(stored, info, out.bytes.get());
    if (why.empty()) why = bufferProblem(out.bytes.get(), info);
    if (!why.empty()) throw corrupt(path, fmt::format("grid '{}': {}", info.name, why));
    return out;
}

}  // namespace vdbmarch
