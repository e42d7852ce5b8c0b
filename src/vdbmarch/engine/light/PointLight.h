#pragma once
/// @file PointLight.h
/// A light at a world position (model.md §2, an option): radiant intensity I, arriving as
/// I / max(r, half the smallest voxel edge)² from the direction toward it, asked per sample
/// point; its shadow ray ends at the light instead of at the medium's box.
#include <cstddef>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct PointLight {
    std::size_t index = 0;   ///< its place among the scene's lights (layers, hashing, the sum's order)
    Vec3 position;           ///< world
    Rgb intensity;           ///< W / sr
    double minDistance = 0;  ///< r is clamped to at least this in I / r² (half the smallest voxel edge)

    /// The light seen from world point x: the unit direction toward it, the distance, and
    /// the irradiance I / max(r, minDistance)².
    struct Arrival {
        Vec3 dir;
        double distance;
        Rgb irradiance;
    };
    Arrival at(const Vec3& x) const {
        const Vec3 d = position - x;
        const double r = length(d);
        const double rc = r > minDistance ? r : minDistance;
        return {r > 0 ? d / r : Vec3(0, 0, 1), r, intensity / (rc * rc)};
    }
};

}  // namespace vdbmarch
