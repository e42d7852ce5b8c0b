#pragma once
/// @file RenderLimits.h
/// The caps a render is checked against before it starts, so that a typo is refused in
/// milliseconds (exit 2) instead of allocating terabytes, running for years or writing
/// Inf/NaN pixels. docs/scene.md lists them.
#include <cstdint>

#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/pipeline/io/exr/ExrWriter.h"
#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

/// Density samples one camera (or lattice shadow) ray may take through M: 2^20.
inline constexpr double kMaxSamplesPerRay = 1048576;
/// Camera rays of one frame, width x height x spp: 2^32 (e.g. 3840x2160 at 512 spp).
inline constexpr double kMaxCameraRays = 4294967296.0;

/// @brief Bytes the frame needs at its peak: the film of `channels` channels (the beauty's
/// four and the layers') plus the larger of the EXR writer's and (when `preview`) the
/// preview's buffers.
/// With `deep`, plus one band of deep samples at their most (DeepBand::worstBytes).
std::uint64_t frameBytes(const CameraSpec& camera, const ExrOptions& exr, bool preview, int channels = 4,
                         bool deep = false);

/// @brief Before loading: the frame's memory (`channels` a pixel) against memoryBudgetBytes(), the camera rays
/// against kMaxCameraRays, and the brightest pixel the scene can produce
/// (Σ irradiance × max phase(g) + background) against 32-bit float's range.
void checkFrameLimits(const Scene& scene, const ExrOptions& exr, bool preview, int channels = 4, bool deep = false);

/// @brief After loading: samples per ray, reach / (step × voxel size), against
/// kMaxSamplesPerRay for `step` and (with the `lattice` estimator) `shadow_step`, where
/// the reach is M's diagonal or, if shorter, 10√3 largest voxel edges per active voxel
/// (the most a ray can cross of dilated leaves); and the optical depth bound
/// density_scale × FLT_MAX × diagonal, which must stay finite in double.
void checkMediumLimits(const Scene& scene, const MediumGeometry& geometry);

/// What bounds the brightest pixel once the grids are read: the boxes rays cross and
/// the largest sanitised value of model.md §8's source grids.
struct SourceExtent {
    const MediumGeometry* density = nullptr;   ///< the medium; null: none (empty grid)
    const MediumGeometry* emission = nullptr;  ///< null: no emission grid
    double emissionMax = 0;                    ///< of the emission grid
    bool temperature = false;                  ///< with a temperature grid...
    double temperatureMax = 0;                 ///< ...its largest value
};

/// @brief After loading, before rendering: the brightest pixel the sources can produce
/// against 32-bit float's range, channel by channel, naming the flag of the term that
/// dominates: point lights at their closest (I × max phase / (half a voxel)²), emission
/// (emission_scale × the grid's largest value × the largest colour, emission or
/// blackbody at the grid's hottest, along twice the media's diagonal), beside the
/// lights and background that checkFrameLimits bounded. A blackbody colour that is not
/// finite at the hottest temperature is refused too.
void checkSourceLimits(const Scene& scene, const SourceExtent& extent);

/// @brief After rendering: every value finite and within its EXR channel's type (half:
/// 65504; Z is float, its empty value the largest float), naming the first pixel that is not.
void checkPixels(const Image& image, const ExrOptions& exr);

/// @brief `requested` worker threads, 0 (all cores) and values above the machine's
/// concurrency both mapped to that concurrency (pixels do not depend on it).
int effectiveThreads(int requested);

}  // namespace vdbmarch
