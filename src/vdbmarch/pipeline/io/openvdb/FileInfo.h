#pragma once
/// @file FileInfo.h
/// `vdbmarch info`: what each grid of a file really holds (read from the trees, not from
/// metadata that can lie), as text or JSON.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

namespace vdbmarch {

struct GridReport {
    GridEntry entry;
    std::array<double, 3> voxelSize{};
    std::uint64_t activeVoxels = 0;
    bool empty = true;
    std::array<int, 3> indexMin{}, indexMax{};       ///< active voxels and tiles
    std::array<double, 3> worldMin{}, worldMax{};    ///< world AABB of the voxels' extent
    std::string transform;                           ///< OpenVDB map type
};

/// @brief Reads every grid of `path`, one at a time; throws an Input error if it cannot.
std::vector<GridReport> inspectFile(const std::string& path);

std::string infoText(const std::string& path, const std::vector<GridReport>& grids);
std::string infoJson(const std::string& path, const std::vector<GridReport>& grids);

}  // namespace vdbmarch
