// The kernel (integrator/RayMarcher.h) in every form a frame can give it — grid terms or
// not, grey or chromatic σt, each sink of film/StepSinks.h — against the closed forms of a
// front-lit, self-emitting slab (model.md §5–6, §8–9). In-process, so the sanitizer build
// runs the one step, the medium's terms and every sink.
#include <gtest/gtest.h>

#include <cmath>

#include "support/ReferencePhase.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/integrator/RayMarcher.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

constexpr double kVoxel = 0.1, kG = 0.3, kScale = 0.7;
const Rgb kSigmaA(0.1, 0.3, 0.9), kSigmaS(0.3, 0.5, 0.7), kEmissionColor(1.0, 0.5, 0.25);

/// Density 1 on x, y ∈ [-40, 40], z ∈ [0, 9] voxels: ∫ d dz = 10 voxels = 1 world unit on
/// the vertical ray, whatever the ramps at the faces look like.
const SparseField& slab() {
    static const LoadedVolume volume = [] {
        auto grid = test::makeBox({-40, -40, 0}, {40, 40, 9}, 1.0f);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
        return test::loadThroughFile(grid, "kernel_slab.vdb");
    }();
    return test::sparseOf(volume);
}

constexpr double kDepth = 1.0;  // ∫ d ds along the ray below
const Vec3 kEye(0.05, 0.05, 1.5), kDown(0, 0, -1);

/// The slab lit from above (toward the camera) and emitting j = scale·d·C, the density
/// its own emission grid: with τ(s) the optical depth per unit σt from the top,
///   scatter = σs·p(−1)·E·(1 − e^−2σtD) / (2σt)  (the shadow depth equals τ),
///   emission = scale·C·(1 − e^−σtD) / σt,
/// both independent of the density's profile (d ds = dτ).
struct Closed {
    Rgb scatter, emission, T;
};
Closed closedForm(const Rgb& sigmaA, const Rgb& sigmaS, bool emits) {
    Closed c;
    for (int k = 0; k < 3; ++k) {
        const double st = sigmaA[k] + sigmaS[k];
        c.scatter[k] = sigmaS[k] * test::hgReference(kG, -1) * (1 - std::exp(-2 * st * kDepth)) / (2 * st);
        c.emission[k] = emits ? kScale * kEmissionColor[k] * (1 - std::exp(-st * kDepth)) / st : 0.0;
        c.T[k] = std::exp(-st * kDepth);
    }
    return c;
}

struct Frame {
    GridTerms terms;
    MarchParams params;
    Frame(const Rgb& sigmaA, const Rgb& sigmaS, bool emits) {
        RenderSettings s;
        s.medium.sigma_a = sigmaA;
        s.medium.sigma_s = sigmaS;
        s.medium.g = kG;
        s.render.step = 0.05;  // voxels: h = 0.005, second-order error ~ (σt h)² < 1e-4
        s.render.min_transmittance = 0;
        s.lights = {DirectionalLightSpec{Vec3(0, 0, 1), Rgb(1.0)}};
        terms.emission = &slab();
        terms.emissionIsDensity = true;
        terms.emissionScale = kScale;
        terms.emissionColor = kEmissionColor;
        params = MarchParams::fromSettings(s, slab().geometry(), 0, emits ? &terms : nullptr);
    }
};

template <class Kind>
using Marcher = RayMarcher<SparseField, ShadowEstimator::Exact, false, Kind>;

constexpr double kRel = 1e-3;

void expectNear(const Rgb& got, const Rgb& want, const char* what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], kRel * want[c] + 1e-12) << what << " channel " << c;
}

template <class Kind>
void expectClosedForm(const Frame& f, const Closed& want) {
    Marcher<Kind> m(slab(), f.params, nullptr, 1.0);
    const Radiance r = m.radiance(kEye, kDown, {3, 1});
    expectNear(r.L, want.scatter + want.emission, "L");
    expectNear(r.T, want.T, "T");
}

template <bool Terms, class Extinction>
void expectEverySink(const Frame& f, const Closed& want) {
    expectClosedForm<FrameKind<Terms, Extinction, NoSink>>(f, want);
    expectClosedForm<FrameKind<Terms, Extinction, LayerSink>>(f, want);
    expectClosedForm<FrameKind<Terms, Extinction, DeepSink>>(f, want);
    expectClosedForm<FrameKind<Terms, Extinction, LayerDeepSink>>(f, want);
}

TEST(Kernel, EveryFormMeetsTheClosedFormsOfALitEmittingSlab) {
    const Frame chromatic(kSigmaA, kSigmaS, true), plain(kSigmaA, kSigmaS, false);
    expectEverySink<true, RgbExtinction>(chromatic, closedForm(kSigmaA, kSigmaS, true));
    expectEverySink<false, RgbExtinction>(plain, closedForm(kSigmaA, kSigmaS, false));
    const Frame grey(Rgb(0.4), Rgb(0.6), true), greyPlain(Rgb(0.4), Rgb(0.6), false);
    expectEverySink<true, GreyExtinction>(grey, closedForm(Rgb(0.4), Rgb(0.6), true));
    expectEverySink<false, GreyExtinction>(greyPlain, closedForm(Rgb(0.4), Rgb(0.6), false));
}

TEST(Kernel, GreyExtinctionIsOnlyFasterForAGreySigma) {
    const Frame grey(Rgb(0.4), Rgb(0.6), true);
    Marcher<FrameKind<true, GreyExtinction, NoSink>> a(slab(), grey.params);
    Marcher<FrameKind<true, RgbExtinction, NoSink>> b(slab(), grey.params);
    const Vec3 oblique = normalize(Vec3(0.3, -0.2, -1));
    for (std::uint32_t s = 0; s < 16; ++s) {
        const Radiance ra = a.radiance(kEye, oblique, {9, s}), rb = b.radiance(kEye, oblique, {9, s});
        EXPECT_TRUE(ra.L == rb.L && ra.T == rb.T) << "sample " << s;
    }
}

TEST(Kernel, LayersSplitTheClosedFormsIntoTheirTerms) {
    const Frame f(kSigmaA, kSigmaS, true);
    const Closed want = closedForm(kSigmaA, kSigmaS, true);
    Marcher<FrameKind<true, RgbExtinction, LayerSink>> m(slab(), f.params);
    const Radiance r = m.radiance(kEye, kDown, {3, 1});
    const RayLayers& layers = m.sink().layers();
    expectNear(layers.scatter, want.scatter, "scatter");
    expectNear(layers.emission, want.emission, "emission");
    ASSERT_EQ(layers.light.size(), 1u);
    expectNear(layers.light[0], want.scatter, "light0");
    // Z: where mean_rgb e^−σtτ first reaches 0.5 (bisection), within a step of it; the
    // slab's top face (the density reaches 0 at z = 10 voxels) is 0.5 below the eye.
    double lo = 0, hi = kDepth;
    for (int i = 0; i < 60; ++i) {
        const double tau = 0.5 * (lo + hi);
        double mean = 0;
        for (int c = 0; c < 3; ++c) mean += std::exp(-(kSigmaA[c] + kSigmaS[c]) * tau) / 3;
        (mean > 0.5 ? lo : hi) = tau;
    }
    ASSERT_LT((r.T[0] + r.T[1] + r.T[2]) / 3, 0.5);
    // The ray's depth where τ = lo, through the ramp [0.5, 0.6] (τ = 5 (s − 0.5)²) then linear.
    const double s = lo < 0.05 ? 0.5 + std::sqrt(lo / 5) : 0.6 + (lo - 0.05);
    EXPECT_NEAR(layers.z, s, 0.005 + 1e-9);
}

TEST(Kernel, DeepSegmentsCoverTheSlabAndCarryItsLight) {
    const Frame f(kSigmaA, kSigmaS, true);
    Marcher<FrameKind<true, RgbExtinction, DeepSink>> m(slab(), f.params, nullptr, 0.05);
    const Radiance r = m.radiance(kEye, kDown, {3, 1});
    const std::vector<DeepSegment>& seg = m.sink().segments();
    ASSERT_GT(seg.size(), 10u);  // none more opaque than 5 %
    Rgb sum(0.0);
    for (std::size_t i = 0; i < seg.size(); ++i) {
        sum += seg[i].L;
        EXPECT_LE(DeepSegmenter::opacity(seg[i].T0, seg[i].T1), 0.05 + 1e-12) << "segment " << i;
        if (i > 0) {
            EXPECT_EQ(seg[i].z0, seg[i - 1].z1) << "segment " << i;  // contiguous medium
        }
    }
    expectNear(sum, r.L, "Σ segment L");
    // The density spans the ray from 0.5 (top face) to 1.6 (bottom ramp's end): within a step.
    EXPECT_NEAR(seg.front().z0, 0.5, 0.005 + 1e-9);
    EXPECT_NEAR(seg.back().z1, 1.6, 0.005 + 1e-9);
    EXPECT_EQ(seg.back().T1, r.T);
}

}  // namespace
}  // namespace vdbmarch
