#include "vdbmarch/film/PixelWindow.h"

#include <fmt/format.h>

#include <cstdint>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {
namespace {

/// Comma- or slash-separated non-negative integers of at most 9 digits, exactly `count`.
bool readInts(const std::string& text, char sep, int count, int* out) {
    std::size_t i = 0;
    for (int k = 0; k < count; ++k) {
        if (k > 0) {
            if (i >= text.size() || text[i] != sep) return false;
            ++i;
        }
        const std::size_t start = i;
        long long v = 0;
        while (i < text.size() && text[i] >= '0' && text[i] <= '9' && i - start < 10) v = v * 10 + (text[i++] - '0');
        if (i == start || i - start > 9) return false;
        out[k] = int(v);
    }
    return i == text.size();
}

}  // namespace

PixelWindow WindowRequest::resolve(int width, int height) const {
    switch (kind) {
        case Kind::Full:
            return {0, 0, width, height};
        case Kind::Crop:
            if (crop.x1 > width || crop.y1 > height)
                throw usageError(fmt::format("--crop {},{},{},{}: outside the {}x{} frame", crop.x0, crop.y0, crop.x1,
                                             crop.y1, width, height));
            return crop;
        case Kind::Tile:
            if (tiles > height)
                throw usageError(fmt::format("--tile {}/{}: more tiles than the frame's {} rows", tile, tiles, height));
            return {0, int(std::int64_t(tile) * height / tiles), width, int(std::int64_t(tile + 1) * height / tiles)};
    }
    return {0, 0, width, height};
}

WindowRequest parseCrop(const std::string& text, const std::string& what) {
    int v[4];
    if (!readInts(text, ',', 4, v))
        throw usageError(fmt::format("{} '{}': expected X0,Y0,X1,Y1, four pixel coordinates (inclusive-exclusive)",
                                     what, text));
    if (v[0] >= v[2] || v[1] >= v[3])
        throw usageError(fmt::format("{} '{}': empty window; expected X0 < X1 and Y0 < Y1", what, text));
    WindowRequest r;
    r.kind = WindowRequest::Kind::Crop;
    r.crop = {v[0], v[1], v[2], v[3]};
    return r;
}

WindowRequest parseTile(const std::string& text, const std::string& what) {
    int v[2];
    if (!readInts(text, '/', 2, v) || v[1] < 1 || v[1] > 65536 || v[0] >= v[1])
        throw usageError(fmt::format("{} '{}': expected I/N with 0 <= I < N <= 65536 (tile I of N, row bands from "
                                     "the top)",
                                     what, text));
    WindowRequest r;
    r.kind = WindowRequest::Kind::Tile;
    r.tile = v[0];
    r.tiles = v[1];
    return r;
}

}  // namespace vdbmarch
