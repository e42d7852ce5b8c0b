#pragma once
/// @file VolumeLoader.h
/// From a .vdb path and a grid request to a validated, sanitised medium (model.md §1).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

namespace vdbmarch {

class SparseField;

/// @brief What loading found, for -v and for warnings the CLI prints.
struct LoadReport {
    GridEntry grid;                   ///< the grid chosen
    std::string gridLabel;            ///< `name` or `name[N]`
    double seconds = 0;               ///< open + read + sanitise
    std::uint64_t nonFinite = 0;      ///< NaN/Inf values read as 0
    std::uint64_t negative = 0;       ///< negative values read as 0
    double background = 0;            ///< the file's background (ignored: it reads as 0)
    std::size_t memoryBytes = 0;      ///< the sanitised tree in memory
    std::vector<std::string> warnings;
};

struct LoadedVolume {
    std::shared_ptr<const SparseField> medium;  ///< null when the grid is empty (a warning says so)
    LoadReport report;
};

/// @brief Opens `path`, picks the grid (empty request = scene.md's default), reads only
/// that grid and validates it. An empty grid loads as no medium (model.md §1 rev 3). Throws an Input error naming the file, the problem and
/// the file's grids when it cannot be rendered.
LoadedVolume loadVolume(const std::string& path, const std::string& gridRequest, Interpolation interp,
                        LevelSetMode levelSets = LevelSetMode::Refuse);

}  // namespace vdbmarch
