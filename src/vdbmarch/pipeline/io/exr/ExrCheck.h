#pragma once
/// @file ExrCheck.h
/// Whether a finished frame is already on disk, for `--skip-existing`.
#include <string>
#include <vector>

namespace vdbmarch {

/// The windows an EXR must have: data window [x, x + width) × [y, y + height) of a
/// fullWidth × fullHeight display window, and its channels.
struct ExrWindows {
    int x = 0, y = 0, width = 0, height = 0, fullWidth = 0, fullHeight = 0;
    std::vector<std::string> channels;  ///< exactly these, in any order; empty: any
};

/// @brief True when `path` opens as an OpenEXR with `windows` and all its pixels read
/// back: a file cut short by a crash elsewhere (vdbmarch renames only complete files), of
/// another crop or resolution, or without the layers asked for now, fails. Never throws.
bool isCompleteExr(const std::string& path, const ExrWindows& windows);

/// @brief True when `path` opens as a deep scanline OpenEXR with `windows` (its channels
/// unchecked) whose every row's sample counts read back, and, when `deepOpacity` > 0, its
/// `vdbmarch:deepOpacity` is that value (as a float). Never throws.
bool isCompleteDeepExr(const std::string& path, const ExrWindows& windows, double deepOpacity = 0);

/// @brief The `vdbmarch:scene` header of the EXR at `path`, or "" when it has none or
/// cannot be read. Never throws.
std::string exrSceneJson(const std::string& path);

/// @brief Whether the EXR at `path` says its grid was empty (`vdbmarch:medium` "empty": its
/// camera framed no medium). Never throws.
bool exrMediumIsEmpty(const std::string& path);

}  // namespace vdbmarch
