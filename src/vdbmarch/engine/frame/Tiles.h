#pragma once
/// @file Tiles.h
/// How the tile loop cuts a window: square tiles, one task's unit of work, and the deep
/// output handed over one row of tiles (a band) at a time.
namespace vdbmarch {

/// A tile's edge in pixels: small enough to balance two to hundreds of threads over a
/// cloud's uneven cost, large enough that a task's setup (a marcher, its accessors) is noise.
inline constexpr int kTileSize = 16;

/// Rows of a deep band (film/DeepBand.h): one row of tiles.
inline constexpr int kDeepBandRows = kTileSize;

}  // namespace vdbmarch
