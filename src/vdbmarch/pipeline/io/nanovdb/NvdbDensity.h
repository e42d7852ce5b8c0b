#pragma once
/// @file NvdbDensity.h
/// A .nvdb's density read natively (model.md §11): a float fog grid's checked buffer
/// (NvdbFile.h) sanitised in place as model.md §1 says — inactive values, NaN/Inf and
/// negative values 0 — and rendered from there as a NanoField, with no OpenVDB tree.
/// Other grids (double, quantised, level sets read as fog, a grid a role shares, one whose
/// bricks do not fit a brick map) are decoded into OpenVDB grids (NvdbGrids.h).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "vdbmarch/engine/Options.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"

namespace vdbmarch {

class DensityField;

/// @brief Whether grid `g` of a .nvdb can be read natively: a float grid that is not a
/// level set.
bool readsNatively(const NvdbGridInfo& g);

/// What sanitising a density saw, in the .vdb loader's terms.
struct DensityCounts {
    double background = 0;           ///< the grid's own (it reads as 0)
    std::uint64_t nonFinite = 0, negative = 0;
    bool positive = false;           ///< some active value > 0
    double sum = 0, max = 0;         ///< over the active values, tiles once per voxel
    std::uint64_t activeVoxels = 0;  ///< voxels and tiles' voxels
    std::array<int, 3> activeLo{{0, 0, 0}}, activeHi{{-1, -1, -1}};
    std::uint64_t memoryBytes = 0;
};

/// @brief Grid `index` of the .nvdb at `path` (readsNatively), read, checked and
/// sanitised, with what sanitising saw in `counts`; the field is null when the grid is
/// empty, and `fits` false (the field null too) when its bricks do not fit a brick map.
std::shared_ptr<const DensityField> readNanoDensity(const std::string& path, const NvdbLayout& layout, std::size_t index,
                                                 const std::string& label, Interpolation interp, DensityCounts& counts,
                                                 bool& fits);

}  // namespace vdbmarch
