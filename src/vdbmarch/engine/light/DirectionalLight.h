#pragma once
/// @file DirectionalLight.h
/// A light at infinity (model.md §2): the same direction and irradiance at every point, so
/// the integrator asks for p(cos θ)·E once per camera ray; its shadow ray runs through
/// the whole medium along the direction toward it.
#include <cstddef>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct DirectionalLight {
    std::size_t index = 0;  ///< its place among the scene's lights (layers, hashing, the sum's order)
    Vec3 dirWorld;          ///< unit, toward the light
    Vec3 dirIndex;          ///< the same direction in index space (not unit): t stays in world units
    Rgb irradiance;         ///< E: on a surface perpendicular to dirWorld, per channel
};

}  // namespace vdbmarch
