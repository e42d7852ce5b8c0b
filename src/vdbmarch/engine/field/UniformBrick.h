#pragma once
/// @file UniformBrick.h
/// A uniform brick: one whose 9³ lattice points (its 8³ cells' corners, the first planes
/// of its upper neighbours included) all hold one value. Its trilinear interpolant is
/// that constant everywhere in the brick, so an `exact` shadow ray crosses it as one
/// chord (ExactOpticalDepth.h). Every sampler provides
///   float uniformDensity(int i, int j, int k);  // the brick holding cell (i, j, k): its
///                                               // one value if uniform and > 0, else 0
/// with the same answer for every brick — the pool and the dense copy from tables built
/// once, the tree by reading the brick — because the walk that asks must give the same
/// bits under every traversal and memory budget (model.md §6).
#include "vdbmarch/core/Brick.h"

namespace vdbmarch {

/// @brief Whether every lattice point of brick `o` holds `value` (the first one read),
/// read through `sampler.corners()` and stopping at the first cell that differs.
template <class SamplerT>
bool latticeUniform(SamplerT& sampler, const BrickOrigin& o, float& value) {
    float v[8];
    sampler.corners(o[0], o[1], o[2], v);
    value = v[0];
    for (int i = 0; i < kBrickSize; ++i)
        for (int j = 0; j < kBrickSize; ++j)
            for (int k = 0; k < kBrickSize; ++k) {
                sampler.corners(o[0] + i, o[1] + j, o[2] + k, v);
                for (int c = 0; c < 8; ++c)
                    if (v[c] != value) return false;
            }
    return true;
}

/// @brief What uniformDensity() answers for a brick latticeUniform() read: its value if
/// uniform and positive, else 0 — the one rule every sampler's table is filled by.
inline float uniformDensityOf(bool uniform, float value) { return uniform && value > 0.0f ? value : 0.0f; }

/// @brief uniformDensity() of brick `o`, read through `sampler.corners()`.
template <class SamplerT>
float readUniformDensity(SamplerT& sampler, const BrickOrigin& o) {
    float value;
    const bool uniform = latticeUniform(sampler, o, value);
    return uniformDensityOf(uniform, value);
}

}  // namespace vdbmarch
