#pragma once
/// @file TestVolumes.h
/// Small real VDB files made with OpenVDB for the tests, and paths to ../shared data.
#include <functional>
#include <string>
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch::test {

/// @brief A fresh folder for this test process (created once, under the system temp dir).
std::string tempDir();

/// @brief A float fog grid with `value` on every voxel of the inclusive index box [lo, hi].
openvdb::FloatGrid::Ptr makeBox(const openvdb::Coord& lo, const openvdb::Coord& hi, float value,
                                const std::string& name = "density");

/// @brief A fog grid sampling world-space density `f` at the voxel centres of `xform`
/// whose world positions fall in [worldLo, worldHi]; voxels with f > 0 are active.
openvdb::FloatGrid::Ptr sampleFunction(const openvdb::math::Transform::Ptr& xform, const openvdb::Vec3d& worldLo,
                                       const openvdb::Vec3d& worldHi, const std::function<float(const openvdb::Vec3d&)>& f);

/// @brief A smooth, compactly supported blob of radius 1 at the origin with lobes, for
/// image tests: f = (1 − r²)² · (0.6 + 0.4 sin(3x) cos(2y)) inside the unit sphere.
float blobDensity(const openvdb::Vec3d& p);

/// @brief Writes grids to tempDir()/fileName and returns the path.
std::string writeVdb(const std::string& fileName, const openvdb::GridPtrVec& grids);

/// @brief Writes grids to tempDir()/fileName as a .vdb, then converts it with NanoVDB's own
/// `nanovdb_convert -f -s all FLAGS` into tempDir()/fileName (a .nvdb); returns that path.
std::string writeNvdb(const std::string& fileName, const openvdb::GridPtrVec& grids, const std::string& flags = "");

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
