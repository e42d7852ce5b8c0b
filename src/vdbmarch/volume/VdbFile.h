#pragma once
/// @file VdbFile.h
/// Opening a .vdb file with OpenVDB, turning every failure into a one-line Input error.
/// Internal to the volume stage (includes OpenVDB).
#include <memory>
#include <string>

#include <openvdb/io/File.h>

#include "vdbmarch/volume/GridCatalog.h"

namespace vdbmarch {

/// @brief Opens `path` for reading (delayed loading off); throws an Input error naming
/// the file when it is missing, not a regular file, unreadable or not a VDB.
std::unique_ptr<openvdb::io::File> openVdbFile(const std::string& path);

/// @brief The grids' metadata and transforms, in file order.
openvdb::GridPtrVecPtr readAllMetadata(openvdb::io::File& file, const std::string& path);

/// @brief Catalog entries (names, N of name[N], types, classes) of `grids`, in order.
std::vector<GridEntry> catalogFromMetadata(const openvdb::GridPtrVec& grids);

}  // namespace vdbmarch
