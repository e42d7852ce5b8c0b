#pragma once
/// @file Renderer.h
/// The engine's entry point: one frame (or a window of it) from the engine's settings and
/// a field set. The plan (FramePlan.h) is made once; the tile loop (TileLoop.h) runs the
/// ray marcher it chose.
#include <array>
#include <cstdint>
#include <functional>

#include "vdbmarch/engine/field/FieldSet.h"
#include "vdbmarch/engine/film/DeepBand.h"
#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/engine/film/Layers.h"
#include "vdbmarch/engine/film/PixelWindow.h"
#include "vdbmarch/engine/frame/Progress.h"
#include "vdbmarch/engine/field/TraversalChoice.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

class Camera;

struct RenderOptions {
    int threads = 0;  ///< 0 = all cores; pixels do not depend on it
    /// @brief Called with the phase's progress at most once per progressInterval seconds, from
    /// whichever worker thread finishes a tile (or a row of the light cache) after the interval
    /// elapsed, never by two threads at once; then once more with done = total if it was called
    /// during the phase. Null: no reports. It must not throw; reporting never changes a pixel.
    std::function<void(const RenderProgress&)> progress;
    double progressInterval = 10;  ///< seconds, > 0
    WindowRequest window;  ///< the part of the frame to render (default: all of it)
    LayerRequest layers;   ///< model.md §9's layers, as film channels after the beauty's
    /// model.md §9's deep output: when set (and deepOpacity > 0), called with each band of
    /// rows' deep samples, top band first, from the calling thread; what it throws ends
    /// the render.
    std::function<void(const DeepBand&)> deep;
    double deepOpacity = kDefaultDeepOpacity;  ///< deep_opacity, in (0, 1]
};

struct RenderStats {
    TraversalChoice traversal;
    double setupSeconds = 0;   ///< dense copy, if any
    double renderSeconds = 0;  ///< the tile loop
    double lightCacheSeconds = 0;          ///< building --light-cache, if on (its pre-pass included)
    double footprintSeconds = 0;           ///< of those, `auto`'s camera pre-pass (BrickFootprint.h)
    SparseLightCache::Stats lightCache;    ///< its size, levels and shadow rays
    std::string lightCacheNote;            ///< why a cache asked for was not used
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

/// @brief Renders the frame `settings` describes (its camera defaults are filled in
/// place) over `fields`: the window options.window of the frame, whose pixels are the
/// full frame's there. Refusals are EngineErrors (EngineError.h), for the caller to word.
RenderOutput renderImage(RenderSettings& settings, const FieldSet& fields, const RenderOptions& options);

/// @brief The camera of `spec` with its unset defaults filled in place: framing the world
/// box of the density's and the emission's M (model.md §8), the unit cube without a medium.
Camera resolveCamera(CameraSpec& spec, const FieldSet& fields);

/// @brief The stratum grid of model.md §4: rows a (largest divisor ≤ √N), columns N / a.
void strata(int spp, int& rows, int& columns);

}  // namespace vdbmarch
