#pragma once
/// @file VdbLayout.h
/// A bounded pre-read of a whole .vdb file, before OpenVDB parses any of it. OpenVDB's
/// reader trusts every size, count and length in the file: it reads a truncated file
/// silently, allocates whatever a corrupt length asks for, loops over a corrupt count,
/// and overflows its buffers on a corrupt compressed block size. This pre-read walks the
/// same structure (header, file metadata, grid descriptors, each grid's metadata,
/// transform, tree topology and leaf buffers) and checks every declared length, count
/// and position against the bytes that remain, so that what OpenVDB then allocates is
/// bounded by the file's size (docs/robustness.md).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch {

/// @brief The active values of a scalar grid, decoded by the pre-read when asked: an
/// active tile counts its whole box. Non-finite values (model.md §1: read as 0) are
/// counted apart, not in min, max or sum.
struct VdbValueStats {
    std::uint64_t count = 0;      ///< finite active values
    std::uint64_t nonFinite = 0;  ///< NaN or ±Inf active values
    double min = 0, max = 0, sum = 0;

    void add(double v, std::uint64_t voxels) {
        if (!(v - v == 0)) {  // NaN or ±Inf
            nonFinite += voxels;
            return;
        }
        if (count == 0 || v < min) min = v;
        if (count == 0 || v > max) max = v;
        sum += v * double(voxels);
        count += voxels;
    }
    double mean() const { return count ? sum / double(count) : 0.0; }
};

/// @brief What the pre-read learned about one grid.
struct VdbGridLayout {
    std::string uniqueName;       ///< the name stored on disk (with OpenVDB's suffix)
    std::string name;             ///< the name without the suffix
    std::string treeType;         ///< e.g. Tree_float_5_4_3 (without _HalfFloat)
    bool halfFloat = false;
    bool instance = false;        ///< shares the tree of another grid
    bool treeChecked = false;     ///< topology and buffers were walked (known tree layout)
    std::uint64_t descriptorStart = 0; ///< byte offset of its descriptor (name, type, positions)
    std::uint64_t streamStart = 0;     ///< byte offset of the grid's stream (after its descriptor)
    std::uint64_t streamBytes = 0;     ///< bytes of the grid's stream in the file
    std::uint64_t leafCount = 0, internalCount = 0;
    std::uint64_t memoryBytes = 0;     ///< upper bound of the tree OpenVDB will build
    /// Active voxels of the tree's topology (an active tile counts its whole box), and
    /// their index bounding box, inclusive (when activeVoxels > 0): what OpenVDB's
    /// activeVoxelCount() and evalActiveVoxelBoundingBox() give, from the masks alone.
    std::uint64_t activeVoxels = 0;
    std::int32_t activeMin[3] = {0, 0, 0}, activeMax[3] = {0, 0, 0};
    /// A float or double grid's active values, when readVdbLayout was asked to decode them.
    bool valuesDecoded = false;
    VdbValueStats values;

    /// What OpenVDB's GridBase reports from the grid's metadata: getName() (the "name"
    /// item), getGridClass() (a "class" string, trimmed and lower-cased, else unknown)
    /// and saveFloatAsHalf() (the "is_saved_as_half_float" bool). `plainMetadata` is false
    /// when "name" or the half flag is stored under another type, whose reading only
    /// OpenVDB can say.
    std::string metaName;
    std::string gridClass = "unknown";
    bool savedAsHalf = false;
    bool plainMetadata = true;
    /// The transform: its map type, and for a linear map its stored fields (LinearMap.h).
    std::string mapType;
    std::array<double, 18> mapFields{};
};

struct VdbLayout {
    unsigned fileVersion = 0;
    std::uint64_t fileBytes = 0;
    bool hasGridOffsets = false;        ///< false: a stream-written file, positions unknown
    std::uint64_t gridCountPos = 0;     ///< byte offset of the int32 grid count (the header ends there)
    std::vector<std::string> gridNames;  ///< names without OpenVDB's suffix, in file order
    std::vector<VdbGridLayout> grids;   ///< in file order

    /// @brief Upper bound of the memory reading grid `i` takes (its tree, or a bound
    /// derived from its stream size when its tree layout is not one the pre-read knows).
    std::uint64_t gridMemoryBound(std::size_t i) const;
};

/// @brief The limits the pre-read enforces beyond "fits in the file" (docs/robustness.md).
struct VdbLayoutLimits {
    static constexpr std::uint32_t maxMetadataItems = 1u << 16;  ///< per file and per grid
    static constexpr std::uint32_t maxGrids = 1u << 16;
    static constexpr std::int32_t maxIndexCoord = 1 << 28;        ///< |index coordinate| bound
};

/// @brief Checks that `path` is a regular file whose every length, count and grid
/// position lies inside it; throws an Input error naming the file and what is truncated
/// or corrupt. Only file formats 222–224 (OpenVDB 1.1 and later) are accepted.
/// `decodeValues`: also decode the voxel values of float and double trees (zip, blosc,
/// half) into VdbGridLayout::values, as `info` does; a render's pre-read skips them.
VdbLayout readVdbLayout(const std::string& path, bool decodeValues = false);

/// @brief The same check on bytes in memory (`name` is used in messages); for the
/// fuzz target and tests.
VdbLayout checkVdbBytes(const std::string& name, const void* data, std::size_t size, bool decodeValues = false);

}  // namespace vdbmarch
