#include "vdbmarch/engine/MarchParams.h"

#include <algorithm>
#include <cmath>

namespace vdbmarch {

MarchParams MarchParams::fromSettings(const RenderSettings& scene, const MediumGeometry& geometry, double stepVoxel) {
    MarchParams p;
    p.geometry = geometry;
    const double v = stepVoxel > 0 ? stepVoxel : geometry.voxelSize;
    p.h = scene.render.step * v;
    p.hs = scene.render.shadow_step * v;
    p.minT = scene.render.min_transmittance;
    p.shadowTauStop = p.minT > 0 ? -std::log(p.minT) : std::numeric_limits<double>::infinity();
    p.shadowEstimator = scene.render.shadow_estimator;
    p.densityScale = scene.medium.density_scale;
    p.g = scene.medium.g;
    p.sigmaT = scene.medium.sigma_a + scene.medium.sigma_s;
    p.sigmaTMin = std::min(p.sigmaT.x, std::min(p.sigmaT.y, p.sigmaT.z));
    for (int c = 0; c < 3; ++c) p.albedo[c] = p.sigmaT[c] > 0 ? scene.medium.sigma_s[c] / p.sigmaT[c] : 0.0;
    p.greySigmaT = p.sigmaT.x == p.sigmaT.y && p.sigmaT.y == p.sigmaT.z;
    p.background = scene.background;
    p.seed = scene.render.seed;
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const LightSpec& l = scene.lights[i];
        if (l.isPoint()) {
            p.lights.point.push_back(PointLight{i, l.position, l.intensity, 0.5 * geometry.voxelSize});
        } else {
            const Vec3 dir = normalize(l.dir);
            p.lights.directional.push_back(DirectionalLight{i, dir, geometry.worldToIndex.applyLinear(dir), l.irradiance});
        }
    }
    return p;
}

}  // namespace vdbmarch
