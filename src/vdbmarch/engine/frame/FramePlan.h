#pragma once
#include <string>
/// @file FramePlan.h
/// What a frame will do, decided once before any pixel and never per sample: the
/// traversal (sparse HDDA or dense DDA), whether a light cache is built and how, and so
/// which ray marcher renders it. Every large allocation is estimated here before any is
/// made: the light cache's bricks first, then a dense copy beside them.
#include <cstdint>

#include "vdbmarch/engine/RenderSettings.h"
#include "vdbmarch/engine/field/TraversalChoice.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"

namespace vdbmarch {

class Camera;
class DensityField;
struct MarchParams;

struct FramePlan {
    TraversalChoice traversal;
    bool lightCache = false;                  ///< build one and look shadow depths up in it
    std::string lightCacheNote;               ///< why a cache asked for is not used ("" if none)
    SparseLightCache::Settings cacheSettings;  ///< how, if lightCache
};

/// @brief Resolves the frame's choices from the settings and the field; throws
/// EngineError for a refused combination or size (GridIndexRange, LightCacheWithoutExact,
/// LightCacheOverBudget, or chooseTraversal's).
FramePlan planFrame(const RenderSettings& settings, const DensityField& density, const MarchParams& params,
                    const Camera& camera);

}  // namespace vdbmarch
