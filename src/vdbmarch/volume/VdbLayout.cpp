#include "vdbmarch/volume/VdbLayout.h"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/version.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

namespace {

/// Reads fixed-size fields and length-prefixed strings, refusing to step past the end.
class BoundedReader {
public:
    BoundedReader(const std::string& path, std::uint64_t size) : mPath(path), mSize(size), mIn(path, std::ios::binary) {}

    template <class T>
    T read(const char* what) {
        T v{};
        bytes(reinterpret_cast<char*>(&v), sizeof(T), what);
        return v;
    }
    std::string string(const char* what) {
        const auto n = read<std::uint32_t>(what);
        check(n, what);
        std::string s(n, '\0');
        bytes(s.data(), n, what);
        return s;
    }
    void skip(std::uint64_t n, const char* what) {
        check(n, what);
        mPos += n;
        mIn.seekg(std::streamoff(mPos));
    }
    void seek(std::uint64_t pos) {
        mPos = pos;
        mIn.seekg(std::streamoff(pos));
    }
    std::uint64_t remaining() const { return mSize - mPos; }

private:
    void check(std::uint64_t n, const char* what) const {
        if (n > mSize - mPos)
            throw inputError(fmt::format("{}: truncated or corrupt VDB file: {} at byte {} needs {} bytes, "
                                         "{} left", mPath, what, mPos, n, mSize - mPos));
    }
    void bytes(char* out, std::uint64_t n, const char* what) {
        check(n, what);
        if (!mIn.read(out, std::streamsize(n))) throw inputError(fmt::format("{}: read error in {}", mPath, what));
        mPos += n;
    }

    std::string mPath;
    std::uint64_t mSize, mPos = 0;
    std::ifstream mIn;
};

}  // namespace

VdbLayout readVdbLayout(const std::string& path) {
    std::error_code ec;
    const std::uint64_t size = std::filesystem::file_size(path, ec);
    if (ec) throw inputError(fmt::format("{}: cannot read: {}", path, ec.message()));
    BoundedReader in(path, size);
    VdbLayout layout;
    // Field order of OpenVDB's io::Archive header (file format 220 and later).
    if (in.read<std::int64_t>("magic number") != std::int64_t(openvdb::OPENVDB_MAGIC))
        throw inputError(fmt::format("{}: not a VDB file (bad magic number)", path));
    layout.fileVersion = in.read<std::uint32_t>("file version");
    if (layout.fileVersion > openvdb::OPENVDB_FILE_VERSION)
        throw inputError(fmt::format("{}: VDB file format {} is newer than this OpenVDB reads ({})", path,
                                     layout.fileVersion, openvdb::OPENVDB_FILE_VERSION));
    if (layout.fileVersion < openvdb::OPENVDB_FILE_VERSION_SELECTIVE_COMPRESSION)
        return layout;  // older layouts: leave the checks to OpenVDB
    in.skip(8, "library version");
    layout.hasGridOffsets = in.read<char>("grid offset flag") != 0;
    if (layout.fileVersion < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION) in.skip(1, "compression flag");
    in.skip(36, "file UUID");
    const auto metaCount = in.read<std::uint32_t>("file metadata count");
    if (metaCount > in.remaining() / 12) throw inputError(fmt::format("{}: corrupt file metadata count {}", path, metaCount));
    for (std::uint32_t i = 0; i < metaCount; ++i) {
        in.string("file metadata name");
        in.string("file metadata type");
        in.skip(in.read<std::uint32_t>("file metadata size"), "file metadata value");
    }
    const auto gridCount = in.read<std::int32_t>("grid count");
    if (gridCount < 0 || std::uint64_t(gridCount) > in.remaining() / 36)
        throw inputError(fmt::format("{}: corrupt grid count {}", path, gridCount));
    if (!layout.hasGridOffsets) return layout;
    for (std::int32_t g = 0; g < gridCount; ++g) {
        const std::string unique = in.string("grid name");
        in.string("grid type");
        if (layout.fileVersion >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING) in.string("instance parent name");
        const auto gridPos = in.read<std::int64_t>("grid position");
        const auto blockPos = in.read<std::int64_t>("grid block position");
        const auto endPos = in.read<std::int64_t>("grid end position");
        const std::string name = openvdb::io::GridDescriptor::stripSuffix(unique);
        if (!(gridPos > 0 && gridPos <= blockPos && blockPos <= endPos && std::uint64_t(endPos) <= size))
            throw inputError(fmt::format("{}: truncated or corrupt VDB file: grid '{}' spans bytes {}..{} of {}", path,
                                         singleLine(name), gridPos, endPos, size));
        layout.gridNames.push_back(name);
        in.seek(std::uint64_t(endPos));
    }
    return layout;
}

}  // namespace vdbmarch
