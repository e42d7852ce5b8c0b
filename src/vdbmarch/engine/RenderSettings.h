#pragma once
/// @file RenderSettings.h
/// What the engine renders a frame with: camera, optical coefficients, lights, background
/// and numerics, in the units of model.md (coefficients in 1 / world unit per unit
/// density, steps in voxels). No file, flag or JSON: the pipeline's Scene adds those.
#include <cstdint>
#include <optional>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/Options.h"
#include "vdbmarch/engine/light/LightSpec.h"

namespace vdbmarch {

struct CameraSpec {
    std::optional<Vec3> eye;     ///< default: framing the medium (model.md §4)
    std::optional<Vec3> lookat;  ///< default: centre of the medium's world box
    Vec3 up{0, 1, 0};
    double fov = 40;             ///< horizontal, degrees, in (0, 180)
    int width = 640;
    int height = 360;
};

struct MediumSpec {
    Rgb sigma_a{0.0};  ///< absorption, 1 / world unit per unit density
    Rgb sigma_s{1.0};  ///< scattering, 1 / world unit per unit density
    double g = 0;      ///< Henyey–Greenstein asymmetry in (-1, 1)
    double density_scale = 1;
    // model.md §8 (used only with the grids a FieldSet names):
    double emission_scale = 1;      ///< ≥ 0
    Rgb emission_color{1.0};        ///< the source's colour without a temperature grid
    double temperature_scale = 1000;  ///< kelvin = scale · (value − offset)
    double temperature_offset = 0;
    BlackbodyMode blackbody_mode = BlackbodyMode::Normalized;
};

/// Sane upper bounds, so that a typo cannot ask for terabytes of film or years of samples.
inline constexpr int kMaxResolution = 65536;
inline constexpr int kMaxSpp = 1 << 20;

struct RenderSpec {
    double step = 0.5;         ///< in voxels of the smallest voxel edge
    double shadow_step = 1.0;  ///< in voxels of the smallest voxel edge; `lattice` only
    ShadowEstimator shadow_estimator = ShadowEstimator::Exact;
    int spp = 1;
    std::uint32_t seed = 0;
    Traversal traversal = Traversal::Auto;
    Interpolation interpolation = Interpolation::Trilinear;
    double min_transmittance = 1e-4;
    /// Option beyond model.md: `exact` shadow depths precomputed per light on a sparse,
    /// adaptive lattice and interpolated, instead of a shadow ray per sample (docs/model.md).
    LightCacheMode light_cache = LightCacheMode::Auto;
};

struct RenderSettings {
    CameraSpec camera;
    MediumSpec medium;
    std::vector<LightSpec> lights{DirectionalLightSpec{}};  ///< model.md §2's default light
    Rgb background{0.0};
    RenderSpec render;
};

}  // namespace vdbmarch
