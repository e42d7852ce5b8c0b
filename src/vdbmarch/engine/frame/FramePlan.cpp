#include "vdbmarch/engine/frame/FramePlan.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/engine/field/DensityField.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/MarchParams.h"

namespace vdbmarch {

namespace {

/// Shadow rays a brick would take per light under exact shadow rays: the camera samples
/// inside it, from its footprint in pixels at the medium's distance times spp, and the
/// samples along a cube's mean chord (2/3 of its edge) at the camera step.
double exactRaysPerBrick(const Camera& camera, const MarchParams& p, int spp) {
    Vec3 lo, hi;
    p.geometry.worldBounds(lo, hi);
    const double dist = std::max(length(0.5 * (lo + hi) - camera.eye()), 1e-300);
    const double edge = 8 * p.geometry.voxelSize;
    const double pixels = std::pow(edge / (dist * camera.pixelAngle()), 2.0);
    return pixels * spp * (2.0 / 3.0) * edge / p.h;
}

}  // namespace

FramePlan planFrame(const RenderSettings& settings, const DensityField& density, const MarchParams& params,
                    const Camera& camera) {
    FramePlan plan;
    // Index boxes near the int32 limits: the samplers read two lattice points past [a, b].
    if (const std::string why = density.geometry().indexRangeProblem(); !why.empty())
        throw EngineError(ErrorKind::Input, EngineProblem::GridIndexRange, why);
    const LightCacheMode mode = settings.render.light_cache;
    if (mode == LightCacheMode::On && params.shadowEstimator != ShadowEstimator::Exact)
        throw EngineError(ErrorKind::Usage, EngineProblem::LightCacheWithoutExact,
                          "the light cache approximates the exact shadow estimator");
    // The cache stays within the budget by leaving bricks to exact shadow rays; what is
    // checked here is the part it cannot leave out.
    std::uint64_t cacheBytes = 0;
    plan.cacheSettings.sigmaTMax = maxComponent(params.medium.sigmaT);
    plan.cacheSettings.budgetBytes = memoryBudgetBytes();
    // The cache holds directional lights' depths: a point light's shadow rays end at it.
    const bool pointLight = !params.lights.point.empty();
    if (mode != LightCacheMode::Off && pointLight)
        plan.lightCacheNote = "light cache not used: a point light's shadow rays end at the light";
    if (mode != LightCacheMode::Off && !pointLight && !params.lights.empty() &&
        params.shadowEstimator == ShadowEstimator::Exact) {
        const std::uint64_t bound = density.brickBound();
        // A brick's list entry and a light's coarsest grid (8 values) per brick and light.
        cacheBytes = saturatingMul(bound, saturatingAdd(sizeof(BrickOrigin) + 8, saturatingMul(params.lights.size(), 48)));
        const bool fits = fitsMemoryBudget(cacheBytes);
        if (mode == LightCacheMode::On && !fits)
            throw EngineError(ErrorKind::Usage, EngineProblem::LightCacheOverBudget,
                              overBudgetMessage(fmt::format("{} light(s) over up to {} bricks", params.lights.size(), bound),
                                                cacheBytes));
        // `on` refines wherever it can; `auto` only while a level costs less than exact
        // rays would, and not at all if even the coarsest does not.
        if (mode == LightCacheMode::Auto)
            plan.cacheSettings.exactRaysPerBrick = exactRaysPerBrick(camera, params, settings.render.spp);
        plan.lightCache = fits && 2 * SparseLightCache::levelCost(3) <= plan.cacheSettings.exactRaysPerBrick;
        if (!plan.lightCache) cacheBytes = 0;
    }
    // `auto` stays in the settings (and so in the header): replayed, it decides alike,
    // where `on` would refine further. What it chose is in the stats.
    plan.traversal = chooseTraversal(density.geometry(), settings.render.traversal, cacheBytes);
    return plan;
}

}  // namespace vdbmarch
