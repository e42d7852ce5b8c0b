#pragma once
/// @file StepLoop.h
/// The one loop of fixed steps over a traversal's spans, for camera rays and `lattice`
/// shadow rays alike (model.md §6): the points t_k = origin + (k + u)·h, k = 0, 1, …,
/// that lie inside a span and before `end`. Every traversal must visit the same t_k in
/// the same order for the same bits: k comes from the fixed lattice, never from where a
/// span begins, and span ends are widened by a hair (1e-9·h): a point that rounding puts
/// just outside a span has density 0 or within rounding of it, and both traversals must
/// take it alike.
#include <cmath>
#include <cstdint>

#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

/// Span ends are widened by kStepPad · h (see above).
inline constexpr double kStepPad = 1e-9;

/// @brief Calls visit(t, k) for each lattice point t = origin + (k + u)·h in ⋃ spans with
/// t < end, in ray order; visit returns false to stop. Returns false if it was stopped.
template <class Visit>
bool forEachStep(const SpanList& spans, double origin, double end, double h, double u, Visit&& visit) {
    const double pad = kStepPad * h;
    std::int64_t k = 0;
    for (const Span& s : spans) {
        const double first = std::ceil((s.t0 - pad - origin) / h - u);
        if (first > double(k)) k = static_cast<std::int64_t>(first);
        for (;; ++k) {
            const double t = origin + (double(k) + u) * h;
            if (t >= end || t > s.t1 + pad) break;
            if (!visit(t, k)) return false;
        }
    }
    return true;
}

}  // namespace vdbmarch
