#pragma once
/// @file Renderer.h
/// The frame: camera, traversal choice, and the parallel tile loop over the image.
#include <array>
#include <cstdint>

#include "vdbmarch/film/Image.h"
#include "vdbmarch/medium/Densify.h"
#include "vdbmarch/scene/Scene.h"

namespace vdbmarch {

class SparseMedium;

struct RenderOptions {
    int threads = 0;  ///< 0 = all cores; pixels do not depend on it
};

struct RenderStats {
    TraversalChoice traversal;
    double setupSeconds = 0;   ///< dense copy, if any
    double renderSeconds = 0;  ///< the tile loop
    double lightCacheSeconds = 0;          ///< building --light-cache, if on
    std::uint64_t lightCacheBytes = 0;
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

/// @brief Renders `scene` (its camera defaults are filled in place) over `medium`.
RenderOutput renderScene(Scene& scene, const SparseMedium& medium, const RenderOptions& options);

/// @brief The stratum grid of model.md §4: rows a (largest divisor ≤ √N), columns N / a.
void strata(int spp, int& rows, int& columns);

}  // namespace vdbmarch
