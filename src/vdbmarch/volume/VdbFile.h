#pragma once
/// @file VdbFile.h
/// Opening a .vdb file with OpenVDB, turning every failure into a one-line Input error.
/// Internal to the volume stage (includes OpenVDB).
#include <memory>
#include <string>

#include <openvdb/io/File.h>

#include "vdbmarch/volume/GridCatalog.h"
#include "vdbmarch/volume/VdbLayout.h"

namespace vdbmarch {

/// @brief An open file and its grid order as stored on disk.
struct VdbFile {
    std::string path;
    std::unique_ptr<openvdb::io::File> file;
    VdbLayout layout;
};

/// @brief Checks the layout (VdbLayout.h), then opens `path` with OpenVDB (no delayed
/// loading); throws an Input error naming the file when it is missing, not a regular
/// file, unreadable, truncated or not a VDB.
VdbFile openVdbFile(const std::string& path);

/// @brief The grids' metadata and transforms, in file order (OpenVDB sorts by name).
openvdb::GridPtrVec readAllMetadata(VdbFile& vdb);

/// @brief Catalog entries (names, N of name[N], types, classes) of `grids`, in order.
std::vector<GridEntry> catalogFromMetadata(const openvdb::GridPtrVec& grids);

}  // namespace vdbmarch
