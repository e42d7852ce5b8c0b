#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

#include "vdbmarch/pipeline/io/GuardedFile.h"
#include "vdbmarch/pipeline/io/openvdb/layout/TreeWalk.h"
#include "vdbmarch/pipeline/io/openvdb/layout/VdbReader.h"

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

// The structure walked here is that of OpenVDB 10's io::Archive, GridDescriptor, MetaMap
// and math::Transform (the tree's in layout/TreeWalk.h). No OpenVDB header is included:
// the pre-read must not depend on what it guards against.

namespace vdbmarch {

namespace {

using namespace vdbfile;

/// GridBase::stringToGridClass: the name trimmed and lower-cased, else "unknown".
std::string gridClassOf(std::string s) {
    const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (!s.empty() && space(s.back())) s.pop_back();
    s.erase(s.begin(), std::find_if_not(s.begin(), s.end(), space));
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s == "level set" || s == "fog volume" || s == "staggered" ? s : "unknown";
}

/// The items GridBase reports back (VdbGridLayout's metadata fields). A later item of a
/// name replaces an earlier one, as MetaMap::insertMeta does.
void gridMetadata(Reader& in, const std::string& name, const std::string& type, std::uint32_t size, VdbGridLayout& g) {
    auto value = [&] {
        std::string v(size, '\0');
        in.bytes(v.data(), size, "metadata value");
        return v;
    };
    if (name == "name") {
        if (type == "string") g.metaName = value();
        g.plainMetadata = g.plainMetadata && type == "string";
    } else if (name == "class") {
        g.gridClass = gridClassOf(type == "string" ? value() : std::string());  // another type: no class
    } else if (name == "is_saved_as_half_float") {
        if (type == "bool") g.savedAsHalf = in.get<std::uint8_t>("metadata value") != 0;
        g.plainMetadata = g.plainMetadata && type == "bool";
    }
}

/// MetaMap::readMeta: a count, then (name, type name, size, value) per item; a grid's
/// items that GridBase reports are noted in `grid`.
void metadata(Reader& in, const char* where, VdbGridLayout* grid = nullptr) {
    const auto count = in.get<std::uint32_t>("metadata count");
    if (count > VdbLayoutLimits::maxMetadataItems || std::uint64_t(count) * 12 > in.remaining())
        in.fail(fmt::format("{} metadata count {} (at most {}, and 12 bytes each)", where, count,
                            VdbLayoutLimits::maxMetadataItems));
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::string name = in.string("metadata name");
        const std::string type = in.string("metadata type name");
        const auto size = in.get<std::uint32_t>("metadata size");
        in.need(size, "metadata value");
        const std::uint64_t start = in.pos();
        if (grid) {
            gridMetadata(in, name, type, size, *grid);
            in.seek(start);
        }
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

/// math::Transform::read: the map type name, then the map's own fields (kept in `grid`
/// for a linear map).
void transform(Reader& in, VdbGridLayout& grid, bool nested = false) {
    static const std::map<std::string, std::uint64_t> mapBytes = {
        {"AffineMap", 128},          {"UnitaryMap", 128},       {"ScaleMap", 120},
        {"UniformScaleMap", 120},    {"TranslationMap", 24},    {"ScaleTranslateMap", 144},
        {"UniformScaleTranslateMap", 144}};
    const std::string type = in.string("transform map type", 64);
    if (!nested) grid.mapType = type;
    if (const auto it = mapBytes.find(type); it != mapBytes.end()) {
        double d[18];
        in.bytes(d, it->second, "transform");
        checkMapFields(in, type, d);
        if (!nested) std::copy(d, d + it->second / 8, grid.mapFields.begin());
    } else if (type == "NonlinearFrustumMap" && !nested) {
        in.skip(48 + 8 + 8, "frustum transform");
        transform(in, grid, true);  // its linear part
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

/// io::Archive::readHeader (formats 222 and later) and the file's metadata; returns the
/// grid count.
std::int32_t fileHeader(Reader& in, VdbLayout& layout) {
    const std::string& path = in.path();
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
    layout.gridCountPos = in.pos();
    const auto gridCount = in.get<std::int32_t>("grid count");
    // A grid needs at least a descriptor (3 strings, 3 positions) and a stream.
    if (gridCount < 0 || std::uint32_t(gridCount) > VdbLayoutLimits::maxGrids ||
        std::uint64_t(gridCount) * 36 > in.remaining())
        throw inputError(fmt::format("{}: corrupt VDB file: grid count {}", path, gridCount));
    return gridCount;
}

/// Where a grid descriptor puts its grid.
struct GridPositions {
    std::int64_t grid = 0, block = 0, end = 0;
    std::uint64_t streamStart = 0;  ///< where the descriptor ends
    std::string label;              ///< the grid's name for messages
};

/// GridDescriptor::read, checked against the file and the grids before it.
VdbGridLayout descriptor(Reader& in, const VdbLayout& layout, std::set<std::string>& uniqueNames, GridPositions& at) {
    const std::string& path = in.path();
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
    at.grid = in.get<std::int64_t>("grid position");
    at.block = in.get<std::int64_t>("grid block position");
    at.end = in.get<std::int64_t>("grid end position");
    at.streamStart = in.pos();
    at.label = singleLine(grid.name.empty() ? std::string("\"\"") : grid.name, 80);
    if (layout.hasGridOffsets) {
        // Archive::writeGrid puts the stream right after the descriptor, then the
        // buffers at blockPos, then the next descriptor at endPos.
        // (An instance has no buffers: its block position is not written.)
        const bool blocksOk = grid.instance || (at.grid <= at.block && at.block <= at.end);
        if (!(std::uint64_t(at.grid) == at.streamStart && blocksOk && at.grid <= at.end &&
              std::uint64_t(at.end) <= in.size()))
            throw inputError(fmt::format("{}: truncated or corrupt VDB file: grid '{}' spans bytes {}..{} of {} "
                                         "(its descriptor ends at {})",
                                         path, at.label, at.grid, at.end, in.size(), at.streamStart));
    }
    if (!uniqueNames.insert(grid.uniqueName).second)
        throw inputError(fmt::format("{}: corrupt VDB file: grid name '{}' appears twice", path,
                                     singleLine(grid.uniqueName, 80)));
    if (grid.instance && (parent == grid.uniqueName || !uniqueNames.count(parent)))
        throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' is an instance of '{}', which does not precede it",
                                     path, at.label, singleLine(parent, 80)));
    return grid;
}

/// io::Archive::readGrid: compression, metadata, transform, topology, buffers.
void gridStream(Reader& in, const VdbLayout& layout, const GridPositions& at, VdbGridLayout& grid, bool decode) {
    in.setContext(fmt::format("grid '{}': ", at.label));
    const auto compression = in.get<std::uint32_t>("grid compression flags");
    if (compression & ~(kCompressZip | kCompressMask | kCompressBlosc))
        in.fail(fmt::format("unknown compression flags 0x{:x}", compression));
    metadata(in, "grid", &grid);
    transform(in, grid);
    TreeKind kind;
    if (!grid.instance && treeKind(grid.treeType, kind)) {
        TreeWalk tree(in, kind, grid.halfFloat, compression, grid, decode);
        tree.topology();
        if (layout.hasGridOffsets && in.pos() != std::uint64_t(at.block))
            in.fail(fmt::format("topology ends at byte {}, the descriptor puts the buffers at {}", in.pos(), at.block));
        tree.buffers();
        if (layout.hasGridOffsets && in.pos() != std::uint64_t(at.end))
            in.fail(fmt::format("buffers end at byte {}, the descriptor says the grid ends at {}", in.pos(), at.end));
        grid.treeChecked = true;
    } else if (grid.instance) {
        if (layout.hasGridOffsets && in.pos() != std::uint64_t(at.end))
            in.fail(fmt::format("instance ends at byte {}, the descriptor says {}", in.pos(), at.end));
    } else if (!layout.hasGridOffsets) {
        // A stream-written file is read front to back: an unknown layout ends the walk.
        in.fail(fmt::format("tree type '{}' cannot be checked in a stream-written file", singleLine(grid.treeType, 64)));
    }
    grid.streamStart = at.streamStart;
    grid.streamBytes = (layout.hasGridOffsets ? std::uint64_t(at.end) : in.pos()) - at.streamStart;
    if (layout.hasGridOffsets) in.seek(std::uint64_t(at.end));
    in.setContext("");
}

VdbLayout walk(Reader& in, bool decode) {
    VdbLayout layout;
    layout.fileBytes = in.size();
    const std::int32_t gridCount = fileHeader(in, layout);
    std::set<std::string> uniqueNames;
    for (std::int32_t g = 0; g < gridCount; ++g) {
        in.setContext(fmt::format("grid descriptor {}: ", g));
        GridPositions at;
        const std::uint64_t descriptorStart = in.pos();
        VdbGridLayout grid = descriptor(in, layout, uniqueNames, at);
        grid.descriptorStart = descriptorStart;
        gridStream(in, layout, at, grid, decode);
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

VdbLayout readVdbLayout(const std::string& path, bool decodeValues) {
    if (path.find('\0') != std::string::npos)
        throw inputError(fmt::format("{}: the path contains a NUL byte", singleLine(path)));
    // Through the file guard: a FIFO, a device or a directory is refused, never waited on.
    GuardedInput file(path);
    if (!file.ok()) throw inputError(fmt::format("{}: {}", shownPath(path), file.problem()));
    FileSource src(path, file.fd(), file.size());
    Reader in(path, src, file.size());
    return walk(in, decodeValues);
}

VdbLayout checkVdbBytes(const std::string& name, const void* data, std::size_t size, bool decodeValues) {
    MemorySource src(static_cast<const char*>(data));
    Reader in(name, src, size);
    return walk(in, decodeValues);
}

}  // namespace vdbmarch
