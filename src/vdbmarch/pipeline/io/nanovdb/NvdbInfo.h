#pragma once
/// @file NvdbInfo.h
/// `info` of a .nvdb (model.md §11), and its grids as a catalogue, without OpenVDB: the
/// metadata of each grid, its map and the value range NanoVDB stored in it, from each
/// grid's checked buffer (NvdbFile.h).
#include <vector>

#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

namespace vdbmarch {

/// @brief The grids in file order: quantised and float grids as "float", double as
/// "double", anything else by NanoVDB's name for it (not scalar, so not rendered).
std::vector<GridEntry> catalogFromNvdb(const NvdbLayout& layout);

/// @brief `info`'s reports of the .nvdb at `path`; a grid that fails its check is listed
/// as unreadable, with why.
std::vector<GridReport> reportsFromNvdb(const std::string& path, const NvdbLayout& layout);

}  // namespace vdbmarch
