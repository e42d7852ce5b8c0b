#pragma once
/// @file VdbLayout.h
/// A bounded pre-read of a .vdb file's header and grid descriptor table, before OpenVDB
/// parses it: OpenVDB reads a truncated file silently (rendering partial data) and can
/// allocate gigabytes on a corrupt name length, and it lists grids sorted by name.
#include <string>
#include <vector>

namespace vdbmarch {

struct VdbLayout {
    unsigned fileVersion = 0;
    bool hasGridOffsets = false;        ///< false: a stream-written file, positions unknown
    std::vector<std::string> gridNames;  ///< names without OpenVDB's suffix, in file order
};

/// @brief Checks that every length and grid position in the header lies inside the
/// file; throws an Input error naming the file and what is truncated or corrupt.
VdbLayout readVdbLayout(const std::string& path);

}  // namespace vdbmarch
