/// @file PointLightInside_test.cpp
/// A point light inside the medium, on a voxel centre, seen by camera rays that pass
/// through it and beside it (issue #24 item 4): model.md §2's E = I / max(r, v/2)² (the
/// clamp at half the smallest voxel edge) and a shadow ray that ends at the light, in a
/// box of constant density where both have closed forms — T_l = exp(−σt ρ r) for a light
/// inside a convex box — integrated along each camera ray by the test's own fine midpoint
/// rule over a grid of positions across the pixel. A renderer that did not clamp (a spike
/// of 1/r²), that traced the shadow ray to the box's face instead of to the light, or that
/// treated the light as directional is far outside the bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

constexpr double kVoxel = 0.1, kLo = -0.05, kHi = 1.55;  // index [0, 15]: world [kLo, kHi]³
constexpr double kSigmaS = 1.0, kSigmaA = 0.5, kIntensity = 2.0;
constexpr int W = 16, H = 16;
constexpr double kFov = 1.6;  // degrees: the frame spans about ±0.4 around the light
const Vec3 kLight(0.7, 0.7, 0.7), kEye(0.7, 0.7, 30);

/// [t0, t1] of eye + t·d inside the box; false if it misses.
bool clip(const Vec3& e, const Vec3& d, double& t0, double& t1) {
    t0 = 0;
    t1 = 1e30;
    for (int a = 0; a < 3; ++a) {
        const double lo = (kLo - e[a]) / d[a], hi = (kHi - e[a]) / d[a];
        t0 = std::max(t0, std::min(lo, hi));
        t1 = std::min(t1, std::max(lo, hi));
    }
    return t0 < t1;
}

/// The in-scattered radiance along one camera ray (density 1, g = 0, no background).
double referenceRay(const Vec3& d) {
    double t0, t1;
    if (!clip(kEye, d, t0, t1)) return 0;
    const int n = 4000;  // 250 points across the clamped peak
    const double h = (t1 - t0) / n, sigmaT = kSigmaS + kSigmaA, clampR = 0.5 * kVoxel, p = 1 / (16 * std::atan(1.0));
    double L = 0;
    for (int k = 0; k < n; ++k) {
        const double t = t0 + (k + 0.5) * h;
        const double r = length(kEye + d * t - kLight), rc = std::max(r, clampR);
        L += std::exp(-sigmaT * (t - t0)) * kSigmaS * p * kIntensity / (rc * rc) * std::exp(-sigmaT * r) * h;
    }
    return L;
}

TEST(PointLightInside, OnAVoxelInsideTheMediumItMatchesTheClosedForms) {
    static const LoadedVolume box = [] {
        auto grid = test::makeBox(openvdb::Coord(0), openvdb::Coord(15), 1.0f);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
        return test::loadThroughFile(grid, "point-inside.vdb", Interpolation::Nearest);
    }();
    RenderSettings s;
    s.camera.eye = kEye;
    s.camera.lookat = kLight;
    s.camera.fov = kFov;
    s.camera.width = W;
    s.camera.height = H;
    s.medium.sigma_s = Rgb(kSigmaS);
    s.medium.sigma_a = Rgb(kSigmaA);
    s.medium.g = 0;
    PointLightSpec point;
    point.position = kLight;
    point.intensity = Rgb(kIntensity);
    s.lights = {point};
    s.background = Rgb(0.0);
    s.render.step = 0.1;  // voxels: the clamped peak is ten steps wide
    s.render.spp = 16;
    s.render.interpolation = Interpolation::Nearest;
    s.render.min_transmittance = 0;
    RenderOptions o;
    o.threads = 2;
    const Image img = renderImage(s, *box.medium, o).image;

    // The pinhole of model.md §4, re-derived: forward −z, right +x, up +y.
    const double tanX = std::tan(kFov * std::atan(1.0) / 90), tanY = tanX * H / W;
    double num = 0, den = 0, sumA = 0, sumB = 0, centre = 0, centreRef = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double ref = 0;
            const int sub = 4;  // positions across the pixel
            for (int b = 0; b < sub; ++b)
                for (int a = 0; a < sub; ++a) {
                    const double u = (2 * (i + (a + 0.5) / sub) / W - 1) * tanX;
                    const double v = (1 - 2 * (j + (b + 0.5) / sub) / H) * tanY;
                    ref += referenceRay(normalize(Vec3(u, v, -1))) / (sub * sub);
                }
            const double got = img.pixel(i, j)[0];
            num += (got - ref) * (got - ref);
            den += ref * ref;
            sumA += got;
            sumB += ref;
            if ((i == W / 2 - 1 || i == W / 2) && (j == H / 2 - 1 || j == H / 2)) {
                centre += got;
                centreRef += ref;
            }
        }
    const double rmse = std::sqrt(num / den), mean = sumA / sumB - 1, mid = centre / centreRef - 1;
    std::printf("point light inside: relative RMSE %.4f, mean %+.4f, the four pixels around it %+.4f\n", rmse, mean, mid);
    // Measured: RMSE 0.11 %, mean 0.00 %, the four pixels −0.04 %. Without the clamp the
    // four pixels would gather ∫ dz / (b² + z²) = π / b from rays a few hundredths away.
    EXPECT_LT(std::abs(mean), 0.003);
    EXPECT_LT(std::abs(mid), 0.01);
    EXPECT_LT(rmse, 0.005);
}

}  // namespace
}  // namespace vdbmarch
