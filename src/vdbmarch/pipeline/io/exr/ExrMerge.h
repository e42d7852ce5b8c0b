#pragma once
/// @file ExrMerge.h
/// `vdbmarch merge`: the tiles (or crops) of one frame joined into its full EXR.
#include <string>
#include <vector>

namespace vdbmarch {

/// @brief Reads `tiles`, which must be vdbmarch EXRs of one frame (the same
/// `vdbmarch:scene`, display window, channels and pixel type) whose data windows lie in the
/// display window and cover it exactly once, and writes `output` atomically: their pixels
/// copied unconverted into one image whose data window is the display window, with the
/// first tile's header (vdbmarch:renderSeconds = the tiles' sum). Errors name the tile:
/// inputError for an unreadable or mismatched tile, a gap or an overlap; usageError for an
/// output that is not .exr; outputError when writing fails.
void mergeTiles(const std::vector<std::string>& tiles, const std::string& output);

}  // namespace vdbmarch
