#pragma once
/// @file NvdbGrids.h
/// A .nvdb file as the volume loader sees a .vdb (model.md §11): its catalogue of grids,
/// the bounds the isolated reader runs under, and each grid that is not read natively
/// (NvdbDensity.h), checked (NvdbFile.h), as the OpenVDB grid NanoVDB decodes it into —
/// quantised values as NanoVDB decodes them — so that sanitising, roles, level sets and
/// every field after it are the .vdb's own.
/// Includes OpenVDB.
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbInfo.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

namespace vdbmarch {

/// @brief What the loader's bounds need of a layout (sizes, active boxes, a memory bound of
/// the OpenVDB tree each grid decodes into), in the .vdb pre-read's form.
VdbLayout vdbLayoutOfNvdb(const NvdbLayout& layout);

/// @brief Grid `index`, read, checked and decoded: a FloatGrid (float and quantised) or
/// a DoubleGrid.
openvdb::GridBase::Ptr readNvdbAsOpenVdb(const std::string& path, const NvdbLayout& layout, std::size_t index);

}  // namespace vdbmarch
