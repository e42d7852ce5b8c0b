/// @file RealPyroQuadrature_test.cpp
/// Real pyro caches (tests/data/pyro/PROVENANCE.md: an EmberGen fire, an OpenUSD smoke
/// with heat) rendered with an emission grid beside the density, against the tests' own
/// quadrature of model.md §8's emission term: both grids read with OpenVDB's reader as §1
/// says, each sampled with OpenVDB's BoxSampler in its own index space, and the camera
/// rays of §4 integrated over the union of both grids' boxes with a fine midpoint rule,
/// L = ∫ T(t) s e(t) dt with T = exp(−σa ∫ d). σs = 0, so no light enters: what is left is
/// the emission, its absorption and the union of supports (EmberGen's temperature reaches
/// past its flames).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/ReferencePhase.h"
#include "support/ReferenceQuadrature.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using test::Quadrature;

/// [t0, t1] of the world ray eye + t·w inside grid q's box, in world units; false if it misses.
bool clipWorld(const Quadrature& q, const Vec3d& eye, const Vec3d& w, double& t0, double& t1) {
    const openvdb::math::Transform& xf = q.grid.transform();
    const Vec3d e = xf.worldToIndex(eye), wi = xf.worldToIndex(eye + w) - e;
    return q.clip(e, wi, t0, t1);
}

/// L and T of one camera ray through density `d` (σa, σs, isotropic) lit by a directional
/// light E from `light` and emitting s·e: model.md §5 + §8, L = ∫ T(t) (σs d(t) p E T_l(t)
/// + s e(t)) dt, every shadow depth by the same midpoint rule (4 points a voxel).
void referenceRayLit(Quadrature& d, Quadrature& e, double sigmaA, double sigmaS, double s, const Vec3d& light,
                     double E, const Vec3d& eye, const Vec3d& w, double& L, double& T) {
    L = 0;
    T = 1;
    double a0, a1, b0, b1;
    const bool hitD = clipWorld(d, eye, w, a0, a1), hitE = clipWorld(e, eye, w, b0, b1);
    if (!hitD && !hitE) return;
    const double t0 = std::min(hitD ? a0 : b0, hitE ? b0 : a0), t1 = std::max(hitD ? a1 : b1, hitE ? b1 : a1);
    const double voxel = std::min(d.voxel, e.voxel);
    const int n = int(std::ceil((t1 - t0) / voxel * 8));
    const double h = (t1 - t0) / n, p = 1 / (4 * test::kPiRef), sigmaT = sigmaA + sigmaS;
    const openvdb::math::Transform &xd = d.grid.transform(), &xe = e.grid.transform();
    const Vec3d li = xd.worldToIndex(Vec3d(0) + light) - xd.worldToIndex(Vec3d(0));
    double tau = 0;
    for (int k = 0; k < n; ++k) {
        const Vec3d x = eye + w * (t0 + (k + 0.5) * h);
        const Vec3d xi = xd.worldToIndex(x);
        const double dx = d.d(xi), ex = e.d(xe.worldToIndex(x));
        double source = s * ex;
        if (dx > 0 && E > 0) {
            double s0, s1;
            const double tl = d.clip(xi, li, s0, s1) ? d.depth(xi, li, 0, s1, 4) : 0;
            source += sigmaS * dx * p * E * std::exp(-sigmaT * tl);
        }
        L += std::exp(-(tau + 0.5 * h * sigmaT * dx)) * source * h;
        tau += h * sigmaT * dx;
    }
    T = std::exp(-tau);
}

/// L and T of one camera ray through density `d` (absorption σa) emitting s·e, unlit.
void referenceRay(Quadrature& d, Quadrature& e, double sigmaA, double s, const Vec3d& eye, const Vec3d& w,
                  double& L, double& T) {
    referenceRayLit(d, e, sigmaA, 0.0, s, Vec3d(0, 0, 1), 0.0, eye, w, L, T);
}

struct Pyro {
    const char* file;
    const char* density;
    const char* emission;
    double sigmaA, scale;
};

TEST(RealPyroQuadrature, EmissionBesideTheDensityMatchesAnIndependentQuadrature) {
    const Pyro files[] = {
        {"openusd_densityAndHeat.vdb", "density", "heat", 1.0, 2.0},
        {"embergen_fire_a_30.vdb", "flames", "temperature", 5.0, 0.5},
    };
    for (const Pyro& f : files) {
        SCOPED_TRACE(f.file);
        const std::string path = std::string(VDBMARCH_SOURCE_DIR) + "/tests/data/pyro/" + f.file;
        const openvdb::FloatGrid::Ptr dg = test::referenceDensity(path, f.density, 0);
        const openvdb::FloatGrid::Ptr eg = test::referenceDensity(path, f.emission, 0);
        ASSERT_TRUE(dg && eg);
        Quadrature qd(*dg), qe(*eg);
        const test::ReferenceCamera cam(eg->transform().indexToWorld((qe.lo + qe.hi) * 0.5),
                                        (eg->transform().indexToWorld(qe.hi) - eg->transform().indexToWorld(qe.lo)).length());
        RenderSettings s;
        cam.apply(s);
        s.medium.sigma_a = Vec3(f.sigmaA);
        s.medium.sigma_s = Vec3(0.0);
        s.medium.emission_scale = f.scale;
        s.render.step = 0.25;
        s.render.min_transmittance = 0;
        RenderOptions o;
        o.threads = 2;
        const LoadedVolume v =
            loadVolume(path, f.density, Interpolation::Trilinear, LevelSetMode::Refuse, ExtraGridNames{f.emission, "", ""});
        ASSERT_TRUE(v.medium && v.emission);
        const Image img = renderImage(s, v.fields(), o).image;

        test::ImageVsReference cmp;
        for (int j = 0; j < cam.H; ++j)
            for (int i = 0; i < cam.W; ++i) {
                double L, T;
                referenceRay(qd, qe, f.sigmaA, f.scale, cam.eye, cam.ray(i, j), L, T);
                cmp.add(img.pixel(i, j), L, T);
            }
        ASSERT_GT(cmp.sumB, 0);
        const double rmse = cmp.rmse(), mean = cmp.mean(), alpha = cmp.alphaMean();
        std::printf("%-32s relative RMSE %.4f, mean %+.4f, alpha mean %+.4f\n", f.file, rmse, mean, alpha);
        // Bounds as RealFileQuadrature's: a lost factor (h, σ, a voxel size) or a support
        // cut to the density's box is far outside them.
        EXPECT_LT(std::abs(mean), 0.003);
        EXPECT_LT(std::abs(alpha), 0.002);
        EXPECT_LT(rmse, 0.005);
    }
}

// Every emission reference above has σs = 0; here the smoke also scatters a directional
// light, so the two source terms of the step (in-scattering and emission) and their
// shared transmittance are checked together.
TEST(RealPyroQuadrature, EmissionAndScatteringTogetherMatchAnIndependentQuadrature) {
    const std::string path = std::string(VDBMARCH_SOURCE_DIR) + "/tests/data/pyro/openusd_densityAndHeat.vdb";
    const openvdb::FloatGrid::Ptr dg = test::referenceDensity(path, "density", 0);
    const openvdb::FloatGrid::Ptr eg = test::referenceDensity(path, "heat", 0);
    ASSERT_TRUE(dg && eg);
    Quadrature qd(*dg), qe(*eg);
    const test::ReferenceCamera cam(dg->transform().indexToWorld((qd.lo + qd.hi) * 0.5),
                                    (dg->transform().indexToWorld(qd.hi) - dg->transform().indexToWorld(qd.lo)).length());
    const double sigmaA = 0.5, sigmaS = 2.0, scale = 1.5, E = 3.0;
    const Vec3d light = Vec3d(0.3, 0.8, 0.52).unit();
    RenderSettings s;
    cam.apply(s);
    s.medium.sigma_a = Vec3(sigmaA);
    s.medium.sigma_s = Vec3(sigmaS);
    s.medium.emission_scale = scale;
    s.lights = {DirectionalLightSpec{Vec3(light.x(), light.y(), light.z()), Rgb(E)}};
    s.render.step = 0.25;
    s.render.min_transmittance = 0;
    s.render.light_cache = LightCacheMode::Off;
    RenderOptions o;
    o.threads = 2;
    const LoadedVolume v =
        loadVolume(path, "density", Interpolation::Trilinear, LevelSetMode::Refuse, ExtraGridNames{"heat", "", ""});
    ASSERT_TRUE(v.medium && v.emission);
    const Image img = renderImage(s, v.fields(), o).image;
    test::ImageVsReference cmp, emissionOnly;
    for (int j = 0; j < cam.H; ++j)
        for (int i = 0; i < cam.W; ++i) {
            double L, T, Le, Te;
            referenceRayLit(qd, qe, sigmaA, sigmaS, scale, light, E, cam.eye, cam.ray(i, j), L, T);
            referenceRayLit(qd, qe, sigmaA, sigmaS, scale, light, 0.0, cam.eye, cam.ray(i, j), Le, Te);
            cmp.add(img.pixel(i, j), L, T);
            emissionOnly.add(img.pixel(i, j), Le, Te);
        }
    ASSERT_GT(cmp.sumB, 0);
    const double rmse = cmp.rmse(), mean = cmp.mean(), alpha = cmp.alphaMean();
    std::printf("openusd_densityAndHeat lit + emitting: relative RMSE %.4f, mean %+.4f, alpha mean %+.4f "
                "(the emission alone is %+.3f of the mean)\n",
                rmse, mean, alpha, emissionOnly.sumB / cmp.sumB);
    // Both terms matter here: neither alone is within the bounds.
    EXPECT_GT(emissionOnly.sumB / cmp.sumB, 0.1);
    EXPECT_LT(emissionOnly.sumB / cmp.sumB, 0.9);
    EXPECT_LT(std::abs(mean), 0.003);
    EXPECT_LT(std::abs(alpha), 0.002);
    EXPECT_LT(rmse, 0.005);
}

}  // namespace
}  // namespace vdbmarch
