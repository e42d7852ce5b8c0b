#pragma once
/// @file VolumeLoader.h
/// From a .vdb path and a grid request to a validated, sanitised medium (model.md §1).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/pipeline/io/GridRole.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

namespace vdbmarch {

class DensityField;
class SparseField;
struct ColorField;
struct FieldSet;

/// @brief What loading found, for -v and for warnings the CLI prints.
struct LoadReport {
    GridEntry grid;                   ///< the grid chosen
    std::string gridLabel;            ///< `name` or `name[N]`
    double seconds = 0;               ///< open + read + sanitise
    std::uint64_t nonFinite = 0;      ///< NaN/Inf values read as 0
    std::uint64_t negative = 0;       ///< negative values read as 0
    double background = 0;            ///< the file's background (ignored: it reads as 0)
    double mean = 0, max = 0;         ///< of the sanitised active values (tiles per voxel)
    double emissionMax = 0, temperatureMax = 0;  ///< largest sanitised values of those grids
    std::size_t memoryBytes = 0;      ///< the sanitised tree in memory
    std::vector<std::string> warnings;
    /// Without any model.md §8 grid asked for: the flags that would use the file's fire
    /// and colour grids (GridRoles.h), "" when it has none.
    std::string fireFlags;
};

struct LoadedVolume {
    /// The density: a SparseField, or a .nvdb's NanoField; null when the grid is empty
    /// (a warning says so).
    std::shared_ptr<const DensityField> medium;
    /// model.md §8's grids, each over its own transform; null when not asked for or empty
    /// (a warning says so). `emission` and `temperature` may be `medium` itself.
    std::shared_ptr<const SparseField> emission, temperature;
    std::shared_ptr<const ColorField> color;
    LoadReport report;

    /// @brief The fields to render: the density (null when its grid is empty) and what
    /// came with it; none at all renders as the background.
    FieldSet fields() const;
    /// @brief No density and no emission: the frame is the background (model.md §1, §8).
    bool empty() const { return !medium && !emission; }
    /// @brief Where the medium is for the checks before a render: the density's
    /// geometry, or a fire's without smoke the emission's; null when empty().
    const MediumGeometry* support() const;
};

/// @brief Opens `path`, picks the grid (empty request = scene.md's default), reads only
/// that grid and the `extra` ones and validates them. An empty density grid loads as no
/// medium (model.md §1 rev 3). Throws an Input error naming the file, the problem and the
/// file's grids when it cannot be rendered; a temperature grid without an emission grid
/// is a Usage error.
LoadedVolume loadVolume(const std::string& path, const std::string& gridRequest, Interpolation interp,
                        LevelSetMode levelSets = LevelSetMode::Refuse, const ExtraGridNames& extra = {});

}  // namespace vdbmarch
