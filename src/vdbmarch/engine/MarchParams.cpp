#include "vdbmarch/engine/MarchParams.h"

#include <cmath>

namespace vdbmarch {

MarchParams MarchParams::fromSettings(const RenderSettings& scene, const MediumGeometry& geometry, double stepVoxel,
                                     const GridTerms* terms) {
    MarchParams p;
    p.geometry = geometry;
    const double v = stepVoxel > 0 ? stepVoxel : geometry.voxelSize;
    p.h = scene.render.step * v;
    p.hs = scene.render.shadow_step * v;
    p.minT = scene.render.min_transmittance;
    p.shadowTauStop = p.minT > 0 ? -std::log(p.minT) : std::numeric_limits<double>::infinity();
    p.shadowEstimator = scene.render.shadow_estimator;
    p.medium = Medium::fromSpec(scene.medium);
    p.medium.terms = terms;
    p.background = scene.background;
    p.seed = scene.render.seed;
    p.lights = LightSet::of(scene.lights, geometry);
    return p;
}

}  // namespace vdbmarch
