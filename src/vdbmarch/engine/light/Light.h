#pragma once
/// @file Light.h
/// What the integrator asks of a light (model.md §2): the direction toward it, in world
/// space for the phase function and in index space for the shadow ray, and the
/// irradiance E it delivers where nothing attenuates it. A directional light answers the
/// same at every point, so the integrator asks once per frame (and p(cos θ)·E once per
/// camera ray); a point light will answer per sample point, with a shadow ray that ends
/// at the light instead of at the medium's box, and touches this folder and the
/// integrator's in-scatter term only.
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct Light {
    Vec3 dirWorld;   ///< unit, toward the light
    Vec3 dirIndex;   ///< the same direction in index space (not unit): t stays in world units
    Rgb irradiance;  ///< E: on a surface perpendicular to dirWorld, per channel
};

}  // namespace vdbmarch
