#pragma once
/// @file CellWalk.h
/// Amanatides–Woo traversal of a uniform grid of cells, the building block of both the
/// dense DDA (unit cells) and each level of the hierarchical DDA (child-node cells).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vdbmarch/engine/majorant/Ray.h"

namespace vdbmarch {

/// @brief Visits, in order, the cells of a `dims` grid of cells of edge `size` whose cell
/// (0,0,0) starts at `origin`, that the ray crosses in [t0, t1] (clipped to the grid box
/// by the caller). Calls visit(cell, ta, tb); stops early when visit returns false.
/// Boundary times are recomputed from cell indices at every step (not accumulated), so
/// long walks do not drift. Visits may have zero length where the ray crosses an edge.
template <class Visit>
void walkCells(const Ray& r, double t0, double t1, const Vec3& origin, double size,
               const std::array<int, 3>& dims, Visit&& visit) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::array<int, 3> cell, step;
    double tNext[3];
    // The entry cell comes from the entry point, clamped into the grid; a ray entering on
    // a face, edge or corner may first get a zero-length visit, which callers ignore.
    const Vec3 p = r.at(t0);
    for (int i = 0; i < 3; ++i) {
        const double c = std::floor((p[i] - origin[i]) / size);
        cell[i] = static_cast<int>(std::min<double>(std::max<double>(c, 0), dims[i] - 1));
        step[i] = r.d[i] > 0 ? 1 : (r.d[i] < 0 ? -1 : 0);
        tNext[i] = step[i] == 0 ? kInf
                                : (origin[i] + (cell[i] + (step[i] > 0 ? 1 : 0)) * size - r.o[i]) / r.d[i];
    }
    double t = t0;
    for (;;) {
        int axis = tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
        const double tEnd = std::max(t, std::min(tNext[axis], t1));
        if (!visit(cell, t, tEnd)) return;
        if (tEnd >= t1) return;
        t = tEnd;
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= dims[axis]) return;
        tNext[axis] = (origin[axis] + (cell[axis] + (step[axis] > 0 ? 1 : 0)) * size - r.o[axis]) / r.d[axis];
    }
}

/// @brief Two levels of walkCells over a grid of `fineDims` cells of edge `fineSize` from
/// `origin`: first its coarse cells (`ratio`³ fine cells each, the last ones clipped to the
/// grid), calling coarse(coarseCell, ta, tb), which returns whether to walk that cell's
/// fine cells; then those, calling fine(fineCell, sa, sb) with the fine cell's index in the
/// whole grid. Clips [t0, t1] to the coarse grid's box itself.
template <class Coarse, class Fine>
void walkNested(const Ray& r, double t0, double t1, const Vec3& origin, double fineSize, int ratio,
                const std::array<int, 3>& fineDims, Coarse&& coarse, Fine&& fine) {
    const std::array<int, 3> coarseDims{(fineDims[0] + ratio - 1) / ratio, (fineDims[1] + ratio - 1) / ratio,
                                        (fineDims[2] + ratio - 1) / ratio};
    const double coarseSize = fineSize * ratio;
    const Vec3 hi = origin + Vec3(coarseDims[0], coarseDims[1], coarseDims[2]) * coarseSize;
    if (!clipToBox(r, origin, hi, t0, t1)) return;
    walkCells(r, t0, t1, origin, coarseSize, coarseDims, [&](const std::array<int, 3>& b, double ta, double tb) {
        if (!coarse(b, ta, tb)) return true;
        const std::array<int, 3> first{b[0] * ratio, b[1] * ratio, b[2] * ratio};
        const std::array<int, 3> dims{std::min(ratio, fineDims[0] - first[0]), std::min(ratio, fineDims[1] - first[1]),
                                      std::min(ratio, fineDims[2] - first[2])};
        const Vec3 o = origin + Vec3(b[0], b[1], b[2]) * coarseSize;
        double ca = ta, cb = tb;
        if (!clipToBox(r, o, o + Vec3(dims[0], dims[1], dims[2]) * fineSize, ca, cb)) return true;
        walkCells(r, ca, cb, o, fineSize, dims, [&](const std::array<int, 3>& c, double sa, double sb) {
            fine(std::array<int, 3>{first[0] + c[0], first[1] + c[1], first[2] + c[2]}, sa, sb);
            return true;
        });
        return true;
    });
}

}  // namespace vdbmarch
