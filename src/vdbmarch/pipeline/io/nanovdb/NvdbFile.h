#pragma once
/// @file NvdbFile.h
/// NanoVDB files (model.md §11) read without trusting a byte: the segment headers and
/// each grid's metadata are read with bounded reads and checked against the file before
/// any buffer is allocated; a grid's buffer is decompressed into exactly the size its
/// metadata gave, its tree checked node by node (every child offset must land on a node
/// of the level below inside the buffer) before any NanoVDB accessor touches it, then its
/// checksum compared. Every refusal is an Input error naming the file and the grid.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vdbmarch {

/// One grid as its metadata describes it.
struct NvdbGridInfo {
    std::string name;
    std::string type;        ///< "float", "double", "fp4", "fp8", "fp16", "fpN", or what else NanoVDB names
    std::string gridClass;   ///< "fog volume", "level set", …
    std::string codec;       ///< "none", "zip", "blosc"
    std::uint32_t gridType = 0, gridClassValue = 0;
    std::uint16_t codecValue = 0;
    std::uint64_t voxels = 0;                    ///< active voxels (tiles per voxel)
    std::int32_t indexLo[3] = {0, 0, 0}, indexHi[3] = {-1, -1, -1};
    double voxelSize[3] = {0, 0, 0};
    std::uint32_t nodes[3] = {0, 0, 0};  ///< leaf, lower and upper nodes
    std::uint64_t gridBytes = 0;  ///< the grid's buffer in memory
    std::uint64_t fileBytes = 0;  ///< its (compressed) bytes in the file
    std::uint64_t offset = 0;     ///< where they start in the file
    bool scalar() const;          ///< a float, double or quantised float grid: one vdbmarch renders
};

struct NvdbLayout {
    std::vector<NvdbGridInfo> grids;
    std::uint64_t fileBytes = 0;
};

/// @brief Whether `path` names a NanoVDB file (its extension, .nvdb).
bool isNvdbPath(const std::string& path);

/// @brief The grids of the .nvdb at `path`, from its headers only.
NvdbLayout readNvdbLayout(const std::string& path);

/// A grid's buffer, checked: a NanoVDB grid of one of the scalar types, aligned as
/// NanoVDB needs (32 bytes), info.gridBytes long.
struct NvdbGrid {
    NvdbGridInfo info;
    std::shared_ptr<std::uint8_t> bytes;
};

/// @brief Reads and checks grid `index` of `layout` (as readNvdbLayout(path) gave it).
NvdbGrid readNvdbGrid(const std::string& path, const NvdbLayout& layout, std::size_t index);

}  // namespace vdbmarch
