#pragma once
/// @file Span.h
/// The traversal's answer: sorted, disjoint parameter intervals where density may be > 0.
#include <algorithm>
#include <vector>

namespace vdbmarch {

struct Span {
    double t0, t1;
};

using SpanList = std::vector<Span>;

/// @brief Appends [t0, t1] to spans found in ray order, merged into the last one where
/// they overlap or touch.
inline void appendSpan(SpanList& spans, double t0, double t1) {
    if (!spans.empty() && spans.back().t1 >= t0) {
        spans.back().t1 = std::max(spans.back().t1, t1);
    } else {
        spans.push_back({t0, t1});
    }
}

/// @brief Sorts spans by start and merges those that overlap or touch, in place.
inline void sortAndMerge(SpanList& spans) {
    if (spans.size() < 2) return;
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.t0 < b.t0; });
    std::size_t w = 0;
    for (std::size_t r = 1; r < spans.size(); ++r) {
        if (spans[r].t0 <= spans[w].t1) {
            spans[w].t1 = std::max(spans[w].t1, spans[r].t1);
        } else {
            spans[++w] = spans[r];
        }
    }
    spans.resize(w + 1);
}

}  // namespace vdbmarch
