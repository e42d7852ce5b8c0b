#pragma once
/// @file PixelWindow.h
/// The part of a frame one process renders: a crop or a band of rows (the pipeline's
/// `--crop X0,Y0,X1,Y1` and `--tile I/N`, pipeline/commands/WindowFlags.h). Its
/// pixels are those of the same window of the full frame, bit for bit (the jitter and
/// every decision depend on the pixel and the full frame, never on the window).
namespace vdbmarch {

/// Pixels [x0, x1) × [y0, y1) of the frame, row 0 at the top.
struct PixelWindow {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool operator==(const PixelWindow& o) const { return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1; }
};

/// A request for part of the frame, resolved once the resolution is known.
struct WindowRequest {
    enum class Kind { Full, Crop, Tile } kind = Kind::Full;
    PixelWindow crop;          ///< Kind::Crop
    int tile = 0, tiles = 1;   ///< Kind::Tile: tile `tile` of `tiles`

    /// @brief The window in a width × height frame. Tiles are bands of whole rows, tile 0
    /// at the top: rows [⌊I·H/N⌋, ⌊(I+1)·H/N⌋). A crop outside the frame, or more tiles
    /// than rows, is an EngineError (CropOutsideFrame, TilesOverRows).
    PixelWindow resolve(int width, int height) const;
};

}  // namespace vdbmarch
