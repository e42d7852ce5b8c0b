#include "vdbmarch/pipeline/commands/RenderLimits.h"

#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <variant>
#include <vector>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/engine/film/DeepBand.h"
#include "vdbmarch/engine/frame/Tiles.h"
#include "vdbmarch/engine/medium/Blackbody.h"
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
        // The lights of uniform irradiance; the others need the medium (checkSourceLimits).
        for (const LightSpec& light : scene.lights)
            std::visit(
                [&](const auto& l) {
                    if constexpr (std::decay_t<decltype(l)>::kUniform) bound += l.irradianceBound(0)[ch] * pMax;
                },
                light);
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

namespace {

/// One source's share of the brightest pixel, and what to tell the user about it.
struct SourceTerm {
    Rgb bound;
    std::string what, lower;
};

/// The largest of each channel of the blackbody colour at temperatures up to `kelvin`:
/// at it and at 96 temperatures spread geometrically from 1 K (where the normalized colour
/// has settled to its limit) up to it; the colour is smooth in K.
Rgb brightestBlackbody(double kelvin, BlackbodyMode mode) {
    Rgb most = blackbodyColor(kelvin, mode);
    for (int i = 0; i < 96 && kelvin > 1; ++i) {
        const Rgb c = blackbodyColor(std::pow(kelvin, i / 96.0), mode);
        for (int k = 0; k < 3; ++k) most[k] = std::max(most[k], c[k]);
    }
    return most;
}

}  // namespace

/// "the directional lights and background": the lights of uniform irradiance, by type.
static std::string uniformTermName() {
    std::string types;
    for (std::size_t i = 0; i < kLightTypeCount; ++i)
        if (isUniform(defaultLight(i))) types += (types.empty() ? "" : " and ") + lightTypes()[i];
    return "the " + (types.empty() ? std::string() : types + " lights and ") + "background";
}

void checkSourceLimits(const Scene& scene, const SourceExtent& extent) {
    if (!extent.density) return;
    const double pMax = henyeyGreensteinMax(scene.medium.g);
    std::vector<SourceTerm> terms;
    // checkFrameLimits' terms, repeated so the sum is the whole pixel.
    SourceTerm fixed{scene.background, uniformTermName(), "their irradiance or the background"};
    double voxel = extent.density->voxelSize;
    if (extent.emission) voxel = std::min(voxel, extent.emission->voxelSize);
    const double closest = 0.5 * voxel;  // a point light's r is never taken below this (engine/light)
    std::array<std::size_t, kLightTypeCount> ofType{};
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const std::size_t n = ++ofType[scene.lights[i].index()];
        std::visit(
            [&](const auto& l) {
                const Rgb bound = l.irradianceBound(closest) * pMax;
                if constexpr (std::decay_t<decltype(l)>::kUniform) {
                    fixed.bound = fixed.bound + bound;
                    return;
                }
                const auto power = l.params().back();  // the power: what to lower
                terms.push_back({bound,
                                 fmt::format("{} light #{} (lights[{}].{}, {}) of {} {:g} seen from half a voxel "
                                             "({:g} world units) away",
                                             l.kType, n, i, power.key, l.kFlag, power.key,
                                             maxComponent(l.*power.member), closest),
                                 std::string("its ") + power.key});
            },
            scene.lights[i]);
    }
    terms.insert(terms.begin(), fixed);
    if (extent.emission) {
        Vec3 lo, hi, elo, ehi;
        extent.density->worldBounds(lo, hi);
        extent.emission->worldBounds(elo, ehi);
        const Vec3 ulo(std::min(lo.x, elo.x), std::min(lo.y, elo.y), std::min(lo.z, elo.z));
        const Vec3 uhi(std::max(hi.x, ehi.x), std::max(hi.y, ehi.y), std::max(hi.z, ehi.z));
        const Vec3 d = uhi - ulo;
        const double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
        const double path = 2 * (m > 0 && std::isfinite(m) ? m * length(d / m) : m);
        const MediumSpec& med = scene.medium;
        Rgb colour = med.emission_color;
        std::string colourText = fmt::format("emission colour {:g} (--emission-color)", maxComponent(colour));
        std::string lower = "--emission-scale or --emission-color";
        if (extent.temperature) {
            const double kelvin = med.temperature_scale * (extent.temperatureMax - med.temperature_offset);
            colour = brightestBlackbody(kelvin, med.blackbody_mode);
            if (!std::isfinite(maxComponent(colour)))
                throw usageError(fmt::format("the temperature grid's largest value {:g} at medium.temperature_scale "
                                             "(--temperature-scale) {:g} and offset {:g} is {:g} K, where the {} "
                                             "blackbody colour is not finite; lower --temperature-scale",
                                             extent.temperatureMax, med.temperature_scale, med.temperature_offset,
                                             kelvin, toString(med.blackbody_mode)));
            colourText = fmt::format("the {} blackbody colour {:.4g} at the grid's hottest, {:g} K "
                                     "(--temperature-scale {:g}, --blackbody-mode)",
                                     toString(med.blackbody_mode), maxComponent(colour), kelvin, med.temperature_scale);
            lower = "--emission-scale, --temperature-scale or --blackbody-mode";
        }
        terms.push_back({colour * (med.emission_scale * extent.emissionMax * path),
                         fmt::format("emission: medium.emission_scale (--emission-scale) {:g} x the emission grid's "
                                     "largest value {:g} x {} along {:g} world units",
                                     med.emission_scale, extent.emissionMax, colourText, path),
                         lower});
    }
    for (int ch = 0; ch < 3; ++ch) {
        double sum = 0;
        const SourceTerm* largest = &terms.front();
        for (const SourceTerm& t : terms) {
            sum += t.bound[ch];
            if (!(t.bound[ch] <= largest->bound[ch])) largest = &t;
        }
        if (sum <= kFloatMax) continue;
        throw usageError(fmt::format("{} can make a pixel as bright as {:.4g}, beyond 32-bit float's {:.4g}; lower {}",
                                     largest->what, largest->bound[ch], kFloatMax, largest->lower));
    }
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
                    "pixel ({}, {}) {} = {:g} {}; lower the lights, emission, background or coefficients{}", i, j,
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
