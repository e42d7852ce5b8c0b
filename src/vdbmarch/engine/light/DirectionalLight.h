#pragma once
/// @file DirectionalLight.h
/// A light at infinity (model.md §2): the same direction and irradiance at every point, so
/// the integrator asks for p(cos θ)·E once per camera ray; its shadow ray runs through
/// the whole medium along the direction toward it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/light/LightParam.h"

namespace vdbmarch {

/// @brief dir / |dir|, but left as is when already unit to 1e-12: normalising twice can
/// change the last bit, and a resolved scene must re-parse to the identical Scene.
/// Expects a finite, non-zero dir.
inline Vec3 normalizeLightDir(const Vec3& dir) {
    const double len = length(dir);
    if (!(len > 1e-150 && len < 1e150))  // the squares under- or overflowed: rescale first
        return normalize(dir / std::max({std::abs(dir.x), std::abs(dir.y), std::abs(dir.z)}));
    return std::abs(len - 1) > 1e-12 ? dir / len : dir;
}

/// @brief The default light direction of model.md §2, normalised.
inline Vec3 defaultLightDir() { return normalize(Vec3(0.3, 0.8, 0.52)); }

struct DirectionalLight {
    std::size_t index = 0;  ///< its place among the scene's lights (layers, hashing, the sum's order)
    Vec3 dirWorld;          ///< unit, toward the light
    Vec3 dirIndex;          ///< the same direction in index space (not unit): t stays in world units
    Rgb irradiance;         ///< E: on a surface perpendicular to dirWorld, per channel
};

/// What a scene says of a directional light (scene.md `lights`; the default light).
struct DirectionalLightSpec {
    static constexpr const char* kType = "directional";
    static constexpr const char* kFlag = "--light";
    static constexpr const char* kFlagFormat = "X,Y,Z,R,G,B or X,Y,Z,E (finite numbers)";
    static constexpr const char* kFlagHelp =
        "directional light X,Y,Z,R,G,B or X,Y,Z,E (toward the light); repeatable, replaces the default light "
        "normalize(0.3,0.8,0.52) with irradiance 3";
    /// The same irradiance everywhere: its bound on a pixel is E itself.
    static constexpr bool kUniform = true;

    Vec3 dir = defaultLightDir();  ///< from the volume toward the light; normalised
    Rgb irradiance{3.0};           ///< W / m², perpendicular to dir

    static constexpr std::array<LightParam<DirectionalLightSpec>, 2> params() {
        return {{{"dir", &DirectionalLightSpec::dir, LightParamKind::Direction, "toward", false},
                 {"irradiance", &DirectionalLightSpec::irradiance, LightParamKind::Power, "irradiance", false}}};
    }
    /// @brief The most irradiance it brings to any point of the medium.
    Rgb irradianceBound(double /*closest*/) const { return irradiance; }

    DirectionalLight light(std::size_t index, const MediumGeometry& geometry) const {
        const Vec3 d = normalize(dir);
        return {index, d, geometry.worldToIndex.applyLinear(d), irradiance};
    }
};

}  // namespace vdbmarch
