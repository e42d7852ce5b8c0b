#pragma once
/// @file ExrCheck.h
/// Whether a finished frame is already on disk, for `--skip-existing`.
#include <string>

namespace vdbmarch {

/// @brief True when `path` opens as an OpenEXR and all its pixels read back: a file cut
/// short by a crash elsewhere (not by vdbmarch, which renames only complete files) fails.
/// Never throws.
bool isCompleteExr(const std::string& path);

/// @brief The `vdbmarch:scene` header of the EXR at `path`, or "" when it has none or
/// cannot be read. Never throws.
std::string exrSceneJson(const std::string& path);

}  // namespace vdbmarch
