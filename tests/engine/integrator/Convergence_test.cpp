// Convergence of the ray marcher to model.md §6's closed forms on a homogeneous slab,
// over many oblique rays and jitter offsets, at steps that do not divide a voxel.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/ReferencePhase.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/integrator/RayMarcher.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

constexpr double kVoxel = 0.1;
using test::hgReference;  // model.md §3 written out: the closed forms skip the product's phase
const Rgb kSigmaA(0.2), kSigmaS(0.6);  // sigma_t = 0.8 per world unit

/// Density 1 on x, y ∈ [-40, 40], z ∈ [0, 9] voxels: along z the trilinear profile ramps
/// over [-1, 0] and [9, 10], so ∫ d dz = 10 voxels and D = 10·v / |ω_z| on any ray
/// through the two large faces.
const SparseField& slab() {
    static const LoadedVolume volume = [] {
        auto grid = test::makeBox({-40, -40, 0}, {40, 40, 9}, 1.0f);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
        return test::loadThroughFile(grid, "slab.vdb");
    }();
    return test::sparseOf(volume);
}

struct Probe {
    Vec3 eye, dir;
    double D;  // ∫ d ds in world units
};

std::vector<Probe> obliqueRays(int n) {
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> xy(-1, 1), lateral(-0.8, 0.8);
    std::vector<Probe> out;
    while (int(out.size()) < n) {
        const Vec3 dir = normalize(Vec3(lateral(rng), lateral(rng), -1));
        if (dir.z > -0.6) continue;  // keep rays through the large faces, away from edges
        out.push_back({Vec3(xy(rng), xy(rng), 1.5), dir, 10 * kVoxel / -dir.z});
    }
    return out;
}

MarchParams paramsFor(double step, const Vec3& lightDir, bool withLight) {
    RenderSettings s;
    s.medium.sigma_a = kSigmaA;
    s.medium.sigma_s = kSigmaS;
    s.medium.g = 0.3;
    s.render.step = step;
    s.render.shadow_step = step;
    s.render.min_transmittance = 0;  // no termination bias in a convergence study
    s.lights = {};
    if (withLight) s.lights.push_back(DirectionalLightSpec{lightDir, Rgb(1.0)});
    return MarchParams::fromSettings(s, slab().geometry());
}

struct Errors {
    double rms = 0, meanAbs = 0;  // RMS over rays and offsets; |mean signed error|
};

/// Relative errors of `quantity` against `exact` over rays × offsets.
template <class Measure, class Exact>
Errors measure(double step, Measure&& quantity, Exact&& exact, int rays = 300, int offsets = 8) {
    double sq = 0, signedSum = 0;
    int n = 0;
    for (const Probe& p : obliqueRays(rays)) {
        for (int o = 0; o < offsets; ++o) {
            const double e = quantity(step, p, std::uint32_t(o)) / exact(p) - 1;
            sq += e * e;
            signedSum += e;
            ++n;
        }
    }
    return {std::sqrt(sq / n), std::abs(signedSum / n)};
}

/// Least-squares slope of log(error) against log(step).
double order(const std::vector<double>& steps, const std::vector<double>& errors) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const int n = int(steps.size());
    for (int i = 0; i < n; ++i) {
        const double x = std::log(steps[i]), y = std::log(errors[i]);
        sx += x; sy += y; sxx += x * x; sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

const std::vector<double> kSteps = {0.3, 0.15, 0.075};

TEST(Convergence, TransmittanceThroughAHomogeneousSlab) {
    std::vector<double> rms;
    for (double step : kSteps) {
        const Errors e = measure(
            step,
            [](double h, const Probe& p, std::uint32_t o) {
                const MarchParams params = paramsFor(h, Vec3(0, 0, 1), false);
                RayMarcher<SparseField, ShadowEstimator::Exact> m(slab(), params);
                return m.radiance(p.eye, p.dir, {7, o}).T[0];
            },
            [](const Probe& p) { return std::exp(-0.8 * p.D); });
        rms.push_back(e.rms);
        std::printf("transmittance step %.3f: rms rel error %.3e, |mean| %.3e\n", step, e.rms, e.meanAbs);
    }
    const double k = order(kSteps, rms);
    std::printf("transmittance: measured order %.2f\n", k);
    // The density is continuous and piecewise linear along the ray, so a jittered
    // full-step rule is second order: measured 1.98; we require ≥ 1.8.
    EXPECT_GE(k, 1.8);
    EXPECT_LT(rms.back(), 9e-5);  // measured 2.93e-5 at step 0.075: 3×
}

void singleScattering(bool frontLit, double rmsBound, double* outOrder, double* outMeanOrder) {
    std::vector<double> rms, mean;
    const double sigmaT = 0.8, sigmaS = 0.6, g = 0.3;
    for (double step : kSteps) {
        const Errors e = measure(
            step,
            [&](double h, const Probe& p, std::uint32_t o) {
                const MarchParams params = paramsFor(h, frontLit ? -p.dir : p.dir, true);
                RayMarcher<SparseField, ShadowEstimator::Exact> m(slab(), params);
                return m.radiance(p.eye, p.dir, {11, o}).L[0];
            },
            [&](const Probe& p) {
                if (frontLit)
                    return sigmaS * hgReference(g, -1) * (1 - std::exp(-2 * sigmaT * p.D)) / (2 * sigmaT);
                return sigmaS * hgReference(g, 1) * p.D * std::exp(-sigmaT * p.D);
            });
        rms.push_back(e.rms);
        mean.push_back(e.meanAbs);
        std::printf("%s step %.3f: rms rel error %.3e, |mean| %.3e\n", frontLit ? "front-lit" : "back-lit", step,
                    e.rms, e.meanAbs);
    }
    *outOrder = order(kSteps, rms);
    *outMeanOrder = order(kSteps, mean);
    std::printf("%s: measured order %.2f (rms), %.2f (mean over offsets)\n", frontLit ? "front-lit" : "back-lit",
                *outOrder, *outMeanOrder);
    EXPECT_LT(rms.back(), rmsBound);
}

// Single scattering with the default `exact` shadow estimator: T_l has no jitter error,
// so only the camera step is left and the jittered full-step rule is second order.
// Measured (deterministic: fixed rays and hashed offsets): front-lit order 2.01 (RMS) /
// 2.26 (mean over offsets), back-lit 2.01 / 1.80; RMS at step 0.075 2.44e-5 / 2.31e-5.
// Required: order ≥ 1.8 (RMS) and ≥ 1.5 (mean), RMS ≤ 3× the measured error.
// (The `lattice` estimator measured 1.57 / 1.97 and 1.34 / 1.48: its first shadow
// sample's offset makes one offset's error first order.)
TEST(Convergence, SingleScatteringFrontLitSlab) {
    double k, km;
    singleScattering(true, 7.5e-5, &k, &km);
    EXPECT_GE(k, 1.8);
    EXPECT_GE(km, 1.5);
}

TEST(Convergence, SingleScatteringBackLitSlab) {
    double k, km;
    singleScattering(false, 7e-5, &k, &km);
    EXPECT_GE(k, 1.8);
    EXPECT_GE(km, 1.5);
}

}  // namespace
}  // namespace vdbmarch
