#pragma once
/// @file CellDepth.h
/// The light cache's near field: the exact optical depth from a point to where its shadow
/// ray leaves the point's own lattice cell. Inside one cell the density is the trilinear
/// interpolant, so this is the `exact` estimator's rule for a single chord (2-point
/// Gauss–Legendre, exact for the cubic along a line); the cache then interpolates τ only
/// at the exit point, on the cell's face, where the field is smoother than it is inside
/// a cell whose density changes steeply.
#include <algorithm>
#include <limits>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/transmittance/ExactOpticalDepth.h"

namespace vdbmarch {

/// @brief ∫ scale·d(x + t·dir) dt from t = 0 to the exit of the cell ⌊x⌋ (trilinear
/// lattice cells), and that exit point, clamped onto the cell. `SamplerT` provides
/// corners(i, j, k, float[8]).
template <class SamplerT>
double cellDepth(SamplerT& sampler, const Vec3& x, const Vec3& dir, double scale, Vec3& exit) {
    const int c[3] = {floorInt(x.x), floorInt(x.y), floorInt(x.z)};
    double tExit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (dir[a] > 0) tExit = std::min(tExit, (c[a] + 1 - x[a]) / dir[a]);
        if (dir[a] < 0) tExit = std::min(tExit, (c[a] - x[a]) / dir[a]);
    }
    if (!(tExit < std::numeric_limits<double>::infinity())) tExit = 0;  // dir = 0: no chord
    tExit = std::max(tExit, 0.0);
    auto onCell = [&](const Vec3& p, int a) { return std::min(double(c[a]) + 1.0, std::max(double(c[a]), p[a])); };
    const Vec3 e = x + tExit * dir;
    exit = Vec3(onCell(e, 0), onCell(e, 1), onCell(e, 2));
    float v[8];
    sampler.corners(c[0], c[1], c[2], v);
    if (uniform(v)) return v[0] > 0.0f ? tExit * double(v[0]) * scale : 0.0;
    return std::max(0.0, gaussChord(v, c, x, dir, 0.0, tExit) * scale);
}

}  // namespace vdbmarch
