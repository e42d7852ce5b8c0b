#pragma once
/// @file Image.h
/// The film: a linear, premultiplied RGBA float image, row 0 at the top. It may hold only
/// a window of the frame (a crop or tile): its pixels are then frame pixels
/// [x, x + width) × [y, y + height) of a fullWidth × fullHeight frame.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbmarch {

struct Image {
    int width = 0;
    int height = 0;
    int x = 0, y = 0;                 ///< where the window starts in the frame
    int fullWidth = 0, fullHeight = 0;  ///< the frame
    std::vector<float> rgba;  ///< width * height * 4, row-major, top row first

    Image() = default;
    Image(int w, int h) : width(w), height(h), fullWidth(w), fullHeight(h), rgba(static_cast<std::size_t>(w) * h * 4, 0.0f) {}
    /// @brief The window [x0, x0 + w) × [y0, y0 + h) of a frameW × frameH frame.
    Image(int x0, int y0, int w, int h, int frameW, int frameH) : Image(w, h) {
        x = x0;
        y = y0;
        fullWidth = frameW;
        fullHeight = frameH;
    }

    bool isWindow() const { return x != 0 || y != 0 || width != fullWidth || height != fullHeight; }

    /// @brief Bytes of a w x h film, computed without overflow (4 floats a pixel).
    static std::uint64_t bytesFor(int w, int h) { return std::uint64_t(w) * std::uint64_t(h) * 4 * sizeof(float); }

    float* pixel(int i, int j) { return &rgba[(static_cast<std::size_t>(j) * width + i) * 4]; }
    const float* pixel(int i, int j) const { return &rgba[(static_cast<std::size_t>(j) * width + i) * 4]; }
};

}  // namespace vdbmarch
