#pragma once
/// @file FileInfo.h
/// `vdbmarch info`: what each grid of a file really holds (read from the trees, not from
/// metadata that can lie), as text or JSON. The pre-read (VdbLayout.h) describes files as
/// OpenVDB writes them; OpenVdbInspect.h reads the rest, and decodes every buffer for
/// `info --verify`.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

namespace vdbmarch {

struct GridReport {
    GridEntry entry;
    std::array<double, 3> voxelSize{};
    std::uint64_t activeVoxels = 0;
    bool empty = true;
    std::array<int, 3> indexMin{}, indexMax{};       ///< active voxels and tiles
    std::array<double, 3> worldMin{}, worldMax{};    ///< world AABB of the voxels' extent
    std::string transform;                           ///< OpenVDB map type
    double voxelVolume = 0;                          ///< world units³ of one voxel
    std::optional<VdbValueStats> values;             ///< float and double grids' active values
    std::string unreadable;                          ///< why OpenVDB cannot read it ("" when it can)
};

/// The σ at which `info` gives each fog grid's optical depth across it (docs/cli.md).
struct InfoMedium {
    double sigmaT = 1;  ///< the largest channel of σa + σs
    double densityScale = 1;
};

/// @brief The reports from the pre-read alone (no OpenVDB): the topology's active voxels
/// and bounds, the metadata, the linear transform and, for a layout read with
/// decodeValues, the active values, as OpenVDB would report them (OpenVdbInspect.h); nullopt when a grid holds what only
/// OpenVDB can say (an instance, a tree layout the pre-read does not know, a frustum map,
/// a name or half flag of an unusual type, a matrix OpenVDB refuses). Throws an Input
/// error for a transform that cannot place voxels.
std::optional<std::vector<GridReport>> reportsFromLayout(const std::string& path, const VdbLayout& layout);

std::string infoText(const std::string& path, const std::vector<GridReport>& grids, const InfoMedium& medium);
std::string infoJson(const std::string& path, const std::vector<GridReport>& grids, const InfoMedium& medium);

}  // namespace vdbmarch
