#pragma once
/// @file TestVolumes.h
/// Small real VDB files made with OpenVDB for the tests, and paths to ../shared data.
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "vdbmarch/volume/VolumeLoader.h"

namespace vdbmarch::test {

/// @brief A fresh folder for this test process (created once, under the system temp dir).
std::string tempDir();

/// @brief A float fog grid with `value` on every voxel of the inclusive index box [lo, hi].
openvdb::FloatGrid::Ptr makeBox(const openvdb::Coord& lo, const openvdb::Coord& hi, float value,
                                const std::string& name = "density");

/// @brief Writes grids to tempDir()/fileName and returns the path.
std::string writeVdb(const std::string& fileName, const openvdb::GridPtrVec& grids);

/// @brief Writes `grid` to a file and loads it back through the product's loader.
LoadedVolume loadThroughFile(const openvdb::FloatGrid::Ptr& grid, const std::string& fileName,
                             Interpolation interp = Interpolation::Trilinear);

/// @brief ../shared/data/vdb/NAME.
std::string sharedVdb(const std::string& name);

/// @brief Runs the vdbmarch binary with `args`, returns its exit code; stderr into `err`.
int runCli(const std::string& args, std::string* out = nullptr, std::string* err = nullptr);

/// @brief Files in `dir` whose names contain `needle` (to find leftover temporaries).
std::vector<std::string> filesContaining(const std::string& dir, const std::string& needle);

}  // namespace vdbmarch::test
