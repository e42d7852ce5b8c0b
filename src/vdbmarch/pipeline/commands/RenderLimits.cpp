#include "vdbmarch/pipeline/commands/RenderLimits.h"

#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/engine/film/DeepBand.h"
#include "vdbmarch/engine/medium/Phase.h"

namespace vdbmarch {
namespace {

constexpr double kFloatMax = std::numeric_limits<float>::max();
constexpr double kHalfMax = 65504.0;

double diagonal(const MediumGeometry& geometry) {
    Vec3 lo, hi;
    geometry.worldBounds(lo, hi);
    const Vec3 d = hi - lo;
    const double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    return m > 0 && std::isfinite(m) ? m * length(d / m) : m;  // no overflow in the squares
}

void checkStep(double step, double voxelSize, double diag, const char* field, const char* flag) {
    const double h = step * voxelSize, samples = diag / h;
    if (!(h > 0) || !std::isfinite(h) || !(samples <= kMaxSamplesPerRay))
        throw usageError(fmt::format("{} ({}) {:g} voxels gives {:.4g} samples per ray through the medium "
                                     "(reach {:g} world units, voxel size {:g}), over the cap of {:.0f}",
                                     field, flag, step, samples, diag, voxelSize, kMaxSamplesPerRay));
}

}  // namespace

std::uint64_t frameBytes(const CameraSpec& camera, const ExrOptions& exr, bool preview, int channels, bool deep) {
    const std::uint64_t writer = exrWriteBytes(camera.width, camera.height, exr, channels);
    const std::uint64_t display = preview ? previewBytes(camera.width, camera.height) : 0;
    const std::uint64_t band = deep ? DeepBand::worstBytes(camera.width, kDeepBandRows) : 0;
    return Image::bytesFor(camera.width, camera.height, channels) + std::max(writer, display) + band;
}

void checkFrameLimits(const Scene& scene, const ExrOptions& exr, bool preview, int channels, bool deep) {
    const CameraSpec& c = scene.camera;
    const std::uint64_t bytes = frameBytes(c, exr, preview, channels, deep);
    if (!fitsMemoryBudget(bytes))
        throw usageError(overBudgetMessage(fmt::format("a {}x{} frame ({} channels: film{}{})", c.width, c.height,
                                                       channels,
                                                       preview ? ", EXR and preview buffers" : " and EXR buffer",
                                                       deep ? ", a band of deep samples" : ""),
                                           bytes));
    const double rays = double(c.width) * double(c.height) * double(scene.render.spp);
    if (rays > kMaxCameraRays)
        throw usageError(fmt::format("{}x{} at {} spp is {:.4g} camera rays per frame, over the cap of {:.0f} "
                                     "(2^32); lower --res or --spp",
                                     c.width, c.height, scene.render.spp, rays, kMaxCameraRays));
    // model.md §6: Σ T_i (1 − e^−τ_i) ≤ 1 and albedo ≤ 1, so no pixel exceeds
    // Σ_l E_l · max p(g) + background, channel by channel.
    const double pMax = henyeyGreensteinMax(scene.medium.g);
    for (int ch = 0; ch < 3; ++ch) {
        double bound = scene.background[ch];
        for (const LightSpec& l : scene.lights) bound += l.irradiance[ch] * pMax;
        if (!(bound <= kFloatMax))
            throw usageError(fmt::format(
                "the lights and background can make a pixel as bright as {:.4g} (sum of irradiance x max phase "
                "{:.4g} for g = {:g}, plus background), beyond 32-bit float's {:.4g}; lower the irradiance or "
                "background",
                bound, pMax, scene.medium.g, kFloatMax));
    }
    for (int ch = 0; ch < 3; ++ch)
        if (!std::isfinite(scene.medium.sigma_a[ch] + scene.medium.sigma_s[ch]))
            throw usageError(fmt::format("medium.sigma_a + medium.sigma_s (--sigma-a + --sigma-s) = {:g} + {:g} "
                                         "overflows double precision",
                                         scene.medium.sigma_a[ch], scene.medium.sigma_s[ch]));
}

/// The longest stretch of one ray that can hold density: M's diagonal, but never more
/// than one dilated leaf's diagonal (10√3 of the largest voxel edges) per active voxel
/// (every traversed leaf has one), so two voxels 4 million apart do not count the void.
double densityReach(const MediumGeometry& geometry) {
    double edge = 0;
    for (int a = 0; a < 3; ++a) edge = std::max(edge, length(geometry.indexToWorld.column(a)));
    const double leaves = double(geometry.activeVoxels) * 10 * std::sqrt(3.0) * edge;
    return std::min(diagonal(geometry), leaves);
}

void checkMediumLimits(const Scene& scene, const MediumGeometry& geometry) {
    const double diag = diagonal(geometry), reach = densityReach(geometry);
    checkStep(scene.render.step, geometry.voxelSize, reach, "render.step", "--step");
    // `exact` shadow rays walk cells, not steps: shadow_step is then unused.
    if (scene.render.shadow_estimator == ShadowEstimator::Lattice)
        checkStep(scene.render.shadow_step, geometry.voxelSize, reach, "render.shadow_step", "--shadow-step");
    // A sample's density is at most density_scale × FLT_MAX (the grid is sanitised and
    // finite); an optical depth sums at most a diagonal's worth of them (twice, for the
    // marcher's padding).
    const double depth = scene.medium.density_scale * kFloatMax * 2 * diag;
    if (!std::isfinite(depth))
        throw usageError(fmt::format("medium.density_scale (--density-scale) {:g} can overflow the optical depth "
                                     "along the medium's diagonal ({:g} world units) in double precision",
                                     scene.medium.density_scale, diag));
}

void checkPixels(const Image& image, const ExrOptions& exr) {
    std::vector<double> limit;
    for (const std::string& name : image.channels) limit.push_back(isHalfChannel(name, exr) ? kHalfMax : kFloatMax);
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
            const float* p = image.pixel(i, j);
            for (int c = 0; c < image.channelCount(); ++c) {
                if (std::isfinite(p[c]) && std::abs(p[c]) <= limit[std::size_t(c)]) continue;
                throw usageError(fmt::format(
                    "pixel ({}, {}) {} = {:g} {}; lower the irradiance, background or coefficients{}", i, j,
                    image.channels[std::size_t(c)], p[c],
                    std::isfinite(p[c]) ? fmt::format("is beyond the half-float maximum {:g}", kHalfMax)
                                        : std::string("is not finite"),
                    exr.half ? " or drop --half" : ""));
            }
        }
}

int effectiveThreads(int requested) {
    const int cores = std::max(1, tbb::info::default_concurrency());
    return requested <= 0 ? 0 : std::min(requested, cores);
}

}  // namespace vdbmarch
