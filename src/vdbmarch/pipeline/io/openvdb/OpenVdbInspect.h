#pragma once
/// @file OpenVdbInspect.h
/// `vdbmarch info --verify`, and `info` on what the pre-read alone cannot describe
/// (instances, point grids, frustum maps, unusual metadata): every grid read and decoded
/// by OpenVDB in an isolated reader, as a render would read it.
#include <string>
#include <vector>

#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"

namespace vdbmarch {

/// @brief Reads every grid of `path`, one at a time; throws an Input error if it cannot.
std::vector<GridReport> inspectWithOpenVdb(const std::string& path);

}  // namespace vdbmarch
