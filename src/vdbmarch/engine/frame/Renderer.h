#pragma once
/// @file Renderer.h
/// The frame: camera, traversal choice, and the parallel tile loop over the image.
#include <array>
#include <cstdint>
#include <functional>

#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/engine/film/PixelWindow.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

class SparseMedium;

/// @brief How far one phase of a frame is: a report for a progress display.
struct RenderProgress {
    enum class Phase { LightCache, Tiles };
    Phase phase = Phase::Tiles;
    std::uint64_t done = 0;   ///< lattice points (light cache) or image tiles finished
    std::uint64_t total = 0;  ///< > 0
    double elapsedSeconds = 0;  ///< since the phase started
    double etaSeconds = -1;     ///< estimated time left, elapsed · (total − done) / done; < 0 when done = 0

    double fraction() const { return total > 0 ? double(done) / double(total) : 1.0; }
};

struct RenderOptions {
    int threads = 0;  ///< 0 = all cores; pixels do not depend on it
    /// @brief Called with the phase's progress at most once per progressInterval seconds, from
    /// whichever worker thread finishes a tile (or a row of the light cache) after the interval
    /// elapsed, never by two threads at once; then once more with done = total if it was called
    /// during the phase. Null: no reports. It must not throw; reporting never changes a pixel.
    std::function<void(const RenderProgress&)> progress;
    double progressInterval = 10;  ///< seconds, > 0
    WindowRequest window;  ///< the part of the frame to render (default: all of it)
};

struct RenderStats {
    TraversalChoice traversal;
    double setupSeconds = 0;   ///< dense copy, if any
    double renderSeconds = 0;  ///< the tile loop
    double lightCacheSeconds = 0;          ///< building --light-cache, if on
    SparseLightCache::Stats lightCache;    ///< its size, levels and shadow rays
    std::uint64_t cameraRays = 0;
    std::uint64_t samples = 0;        ///< camera-ray density samples
    std::uint64_t shadowSamples = 0;  ///< shadow-ray density samples
};

struct RenderOutput {
    Image image;
    RenderStats stats;
    std::array<float, 16> worldToCamera{};
    std::array<float, 16> worldToNDC{};
};

/// @brief Renders `scene` (its camera defaults are filled in place) over `medium`: the
/// window options.window of the frame, whose pixels are the full frame's there.
RenderOutput renderImage(RenderSettings& scene, const SparseMedium& medium, const RenderOptions& options);

/// @brief The stratum grid of model.md §4: rows a (largest divisor ≤ √N), columns N / a.
void strata(int spp, int& rows, int& columns);

}  // namespace vdbmarch
