#pragma once
/// @file Light.h
/// What the integrator asks of a light (model.md §2): the direction toward it, in world
/// space for the phase function and in index space for the shadow ray, and the
/// irradiance E it delivers where nothing attenuates it. A directional light answers the
/// same at every point, so the integrator asks once per frame (and p(cos θ)·E once per
/// camera ray); a point light answers per sample point (at(): the direction toward it
/// and I / r²), with a shadow ray that ends at the light instead of at the medium's box.
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct Light {
    Vec3 dirWorld;   ///< unit, toward the light (directional)
    Vec3 dirIndex;   ///< the same direction in index space (not unit): t stays in world units
    Rgb irradiance;  ///< E: on a surface perpendicular to dirWorld, per channel (directional)

    bool point = false;
    Vec3 position;           ///< world (point)
    Rgb intensity;           ///< W / sr (point)
    double minDistance = 0;  ///< r is clamped to at least this in I / r² (half the smallest voxel edge)

    /// A point light seen from world point x: the unit direction toward it, the distance,
    /// and the irradiance I / max(r, minDistance)².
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
