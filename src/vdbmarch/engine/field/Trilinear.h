#pragma once
/// @file Trilinear.h
/// The one interpolation formula shared by the sparse and dense media, so that both
/// give bit-identical densities (model.md §6: HDDA and DDA must agree).

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

/// @brief ⌊x⌋ for |x| < 2³¹ (index coordinates are kept inside that, MediumGeometry::
/// kIndexMargin). The same value as std::floor, which without SSE4.1 (not in the x86-64
/// baseline) is a branchy libm-style sequence on the hottest path of every lookup.
inline int floorInt(double x) {
    const int i = static_cast<int>(x);  // truncates toward zero
    return i - (x < double(i) ? 1 : 0);
}

/// @brief Trilinear blend of corners v[(dx<<2)|(dy<<1)|dz] at fractions (fx, fy, fz).
[[gnu::always_inline]] inline double trilinear(const float v[8], double fx, double fy, double fz) {
    const double z00 = v[0] + (v[1] - double(v[0])) * fz;
    const double z01 = v[2] + (v[3] - double(v[2])) * fz;
    const double z10 = v[4] + (v[5] - double(v[4])) * fz;
    const double z11 = v[6] + (v[7] - double(v[6])) * fz;
    const double y0 = z00 + (z01 - z00) * fy;
    const double y1 = z10 + (z11 - z10) * fy;
    return y0 + (y1 - y0) * fx;
}

/// @brief The density at index point p of a sampler that provides voxel(i, j, k) and
/// corners(i, j, k, v[8]): the nearest voxel's value, or trilinear() over p's cell.
template <class SamplerT>
double densityAt(SamplerT& sampler, const Vec3& p, bool nearest) {
    if (nearest) return sampler.voxel(floorInt(p.x + 0.5), floorInt(p.y + 0.5), floorInt(p.z + 0.5));
    const int bx = floorInt(p.x), by = floorInt(p.y), bz = floorInt(p.z);
    float v[8];
    sampler.corners(bx, by, bz, v);
    return trilinear(v, p.x - bx, p.y - by, p.z - bz);
}

}  // namespace vdbmarch
