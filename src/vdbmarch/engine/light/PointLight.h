#pragma once
/// @file PointLight.h
/// A light at a world position (model.md §2, an option): radiant intensity I, arriving as
/// I / max(r, half the smallest voxel edge)² from the direction toward it, asked per sample
/// point; its shadow ray ends at the light instead of at the medium's box.
#include <array>
#include <cstddef>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/light/LightParam.h"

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

/// What a scene says of a point light: both fields required (no default place or power).
struct PointLightSpec {
    static constexpr const char* kType = "point";
    static constexpr const char* kFlag = "--point-light";
    static constexpr const char* kFlagFormat =
        "X,Y,Z,R,G,B or X,Y,Z,I (finite numbers: world position, intensity in W/sr)";
    static constexpr const char* kFlagHelp =
        "point light X,Y,Z,R,G,B or X,Y,Z,I: world position and radiant intensity in W/sr, lighting I/r^2 (r at "
        "least half a voxel); repeatable, with --light replaces the default light (the --light lights first, then "
        "these)";
    /// Its irradiance grows as the light is approached: its bound is taken at the closest.
    static constexpr bool kUniform = false;

    Vec3 position{0.0};  ///< world
    Rgb intensity{0.0};  ///< radiant intensity, W / sr

    static constexpr std::array<LightParam<PointLightSpec>, 2> params() {
        return {{{"position", &PointLightSpec::position, LightParamKind::Position, "at", true},
                 {"intensity", &PointLightSpec::intensity, LightParamKind::Power, "intensity", true}}};
    }
    /// @brief The most irradiance it brings to a point at least `closest` from it (a dark
    /// light adds nothing, even where closest² underflows to 0).
    Rgb irradianceBound(double closest) const {
        return maxComponent(intensity) > 0 ? intensity / (closest * closest) : Rgb(0.0);
    }

    PointLight light(std::size_t index, const MediumGeometry& geometry) const {
        return {index, position, intensity, 0.5 * geometry.voxelSize};
    }
};

}  // namespace vdbmarch
