#pragma once
/// @file DeepBand.h
/// Rows of a window's deep samples (model.md §9), as the renderer hands them to a writer
/// (frame/Tiles.h says how many rows).
#include <cstdint>
#include <vector>

#include "vdbmarch/engine/film/DeepPixel.h"

namespace vdbmarch {

struct DeepBand {
    int x = 0, y = 0;          ///< frame pixel of the band's first sample row
    int width = 0, rows = 0;   ///< the window's width, the band's rows
    std::vector<std::uint32_t> counts;  ///< samples per pixel, row-major
    std::vector<DeepSample> samples;    ///< every pixel's samples in turn, front to back

    /// @brief Bytes a band of `rows` × `width` pixels may take at most (kMaxDeepSamples
    /// each), three times over: the tiles' samples, the band gathered from them, and a
    /// writer's copy of it.
    static std::uint64_t worstBytes(int width, int rows) {
        return 3 * std::uint64_t(width) * std::uint64_t(rows) *
               (std::uint64_t(kMaxDeepSamples) * sizeof(DeepSample) + sizeof(std::uint32_t));
    }
};

}  // namespace vdbmarch
