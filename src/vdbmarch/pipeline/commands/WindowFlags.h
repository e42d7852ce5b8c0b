#pragma once
/// @file WindowFlags.h
/// `--crop X0,Y0,X1,Y1` and `--tile I/N` read into the engine's WindowRequest.
#include <string>

#include "vdbmarch/engine/film/PixelWindow.h"

namespace vdbmarch {

/// @brief "X0,Y0,X1,Y1", four integers with X0 < X1 and Y0 < Y1 (checked against the frame
/// by resolve); errors name `what`.
WindowRequest parseCrop(const std::string& text, const std::string& what);

/// @brief "I/N" with 0 ≤ I < N ≤ 65536: the I-th (0-based) of N tiles; errors name `what`.
WindowRequest parseTile(const std::string& text, const std::string& what);

}  // namespace vdbmarch
