#include "vdbmarch/pipeline/commands/WindowFlags.h"

#include <fmt/format.h>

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
