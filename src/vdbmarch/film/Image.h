#pragma once
/// @file Image.h
/// The film: a linear, premultiplied RGBA float image, row 0 at the top.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbmarch {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgba;  ///< width * height * 4, row-major, top row first

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0.0f) {}

    /// @brief Bytes of a w x h film, computed without overflow (4 floats a pixel).
    static std::uint64_t bytesFor(int w, int h) { return std::uint64_t(w) * std::uint64_t(h) * 4 * sizeof(float); }

    float* pixel(int i, int j) { return &rgba[(static_cast<std::size_t>(j) * width + i) * 4]; }
    const float* pixel(int i, int j) const { return &rgba[(static_cast<std::size_t>(j) * width + i) * 4]; }
};

}  // namespace vdbmarch
