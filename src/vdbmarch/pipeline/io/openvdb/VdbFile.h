#pragma once
/// @file VdbFile.h
/// Opening a .vdb file with OpenVDB, turning every failure into a one-line Input error,
/// and the checks on what OpenVDB read. Internal to the volume stage (includes OpenVDB).
/// Everything here that parses the file runs inside runIsolated (IsolatedRead.h), after
/// readVdbLayout (VdbLayout.h) has checked the file's structure.
#include <memory>
#include <string>
#include <vector>

#include <openvdb/io/File.h>

#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

namespace vdbmarch {

/// @brief An open file and its grid order as stored on disk.
struct VdbFile {
    std::string path;
    std::unique_ptr<openvdb::io::File> file;
    VdbLayout layout;        ///< the grids `file` holds
    /// A grid of a tree type this OpenVDB does not register makes io::File refuse the
    /// whole file, so such grids are left out of `file` (it opens a copy without them):
    /// `fullLayout` is the file's, `unregistered[i]` whether its grid i was left out.
    VdbLayout fullLayout;
    std::vector<bool> unregistered;
};

/// @brief openvdb::initialize() once, with OpenVDB's own logging silenced.
void initOpenVdb();

/// @brief Opens `path` with OpenVDB (no delayed loading) after `layout` checked it,
/// leaving out grids of unregistered types; throws an Input error naming the file when
/// OpenVDB cannot.
VdbFile openVdbFile(const std::string& path, VdbLayout layout);

/// @brief The grids' metadata and transforms, in file order (OpenVDB sorts by name).
openvdb::GridPtrVec readAllMetadata(VdbFile& vdb);

/// @brief Reads the grid list of a .vdb file with OpenVDB, in an isolated reader; throws
/// an Input error if it cannot.
std::vector<GridEntry> readGridCatalog(const std::string& path);

/// @brief Catalog entries (names, N of name[N], types, classes) of `grids`, in order.
std::vector<GridEntry> catalogFromMetadata(const openvdb::GridPtrVec& grids);

/// @brief The catalog as bytes (CBOR) and back, to hand it from an isolated read to the caller.
std::string catalogToJson(const std::vector<GridEntry>& grids);
std::vector<GridEntry> catalogFromJson(const std::string& json);

/// @brief Refuses a transform with non-finite or absurd entries (|entry| > 1e15), a
/// (nearly) singular one, or voxels smaller than 1e-15 per axis.
void checkTransform(const std::string& path, const std::string& label, const openvdb::math::Transform& xf);

/// @brief Refuses a tree whose root table is inconsistent (a child stored under a key
/// other than its own origin, which makes OpenVDB's lookups miss the node).
void checkTopology(const std::string& path, const std::string& label, const openvdb::GridBase& grid);

}  // namespace vdbmarch
