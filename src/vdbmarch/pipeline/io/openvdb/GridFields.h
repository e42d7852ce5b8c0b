#pragma once
/// @file GridFields.h
/// Internal to the loader: from a grid as the isolated reader handed it over to what the
/// engine renders — its placement (model.md §1: the map A, the box M, checks that it can
/// place voxels) and, for model.md §8's grids, a sanitised scalar field or a clamped
/// colour channel. Includes OpenVDB.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "vdbmarch/core/Affine.h"
#include "vdbmarch/core/openvdb/Grids.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/field/openvdb/ColorField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {

/// @brief The column-vector affine map of an OpenVDB transform's linear map.
Affine affineOf(const openvdb::math::Transform& xf);

/// @brief The medium's geometry (model.md §1) from a grid's index-to-world map and its
/// active voxels' box and count, whatever the tree; an Input error for a singular map or
/// a box world positions cannot place.
MediumGeometry placedGeometry(const std::string& path, const std::string& label, const Affine& indexToWorld,
                              const std::array<int, 3>& activeLo, const std::array<int, 3>& activeHi,
                              std::uint64_t activeVoxels, Interpolation interp);

/// @brief The medium's geometry (model.md §1) from the grid's transform and active
/// voxels; an Input error for a singular map or a box world positions cannot place.
MediumGeometry geometryOf(const std::string& path, const std::string& label, const openvdb::FloatGrid& grid,
                          Interpolation interp);

/// @brief A scalar grid of §8 (`role`: "emission grid", ...) as a field, sanitised as the
/// density is, over its own transform; null when empty. A warning in `report` says so,
/// or that it holds nothing above 0; its memory is added to the report's, and `max` is its
/// largest sanitised value.
std::shared_ptr<const SparseField> scalarField(const std::string& path, const GridEntry& entry, const char* role,
                                               const openvdb::GridBase::Ptr& base, Interpolation interp,
                                               LoadReport& report, double& max);

/// @brief Channel `c` of a colour grid: a vec3 grid's component, or a scalar grid. Adds
/// its NaN/±Inf components (read as 0) to `nonFinite` and its memory to the report's.
ColorChannel colorChannel(const std::string& path, const GridEntry& entry, const openvdb::GridBase::Ptr& base, int c,
                          Interpolation interp, LoadReport& report, std::uint64_t& nonFinite);

}  // namespace vdbmarch
