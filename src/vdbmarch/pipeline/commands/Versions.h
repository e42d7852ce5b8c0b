#pragma once
/// @file Versions.h
/// One line with the versions of vdbmarch and the libraries it was built against.
#include <string>

namespace vdbmarch {

/// @brief e.g. "vdbmarch 0.1.0 (OpenVDB 10.0.1, OpenImageIO 2.4.7, OpenColorIO 2.1.2, oneTBB 2021.8)".
std::string versionLine();

}  // namespace vdbmarch
