// Henyey–Greenstein: normalisation, mean cosine, and model.md §3's sign convention.
#include <gtest/gtest.h>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/medium/Phase.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

/// ∫ f(cosθ) dω over the sphere by the midpoint rule in cosθ (2π from the azimuth).
template <class F>
double sphereIntegral(F&& f, int n = 200000) {
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double mu = -1 + (i + 0.5) * 2.0 / n;
        sum += f(mu);
    }
    return sum * 2.0 / n * 2 * kPi;
}

class HenyeyGreenstein : public ::testing::TestWithParam<double> {};

TEST_P(HenyeyGreenstein, NormalisedWithMeanCosineG) {
    const double g = GetParam();
    // Midpoint rule on a smooth integrand, 2e5 intervals: error < 1e-6 even at g = 0.9.
    EXPECT_NEAR(sphereIntegral([&](double mu) { return henyeyGreenstein(g, mu); }), 1.0, 1e-6);
    EXPECT_NEAR(sphereIntegral([&](double mu) { return mu * henyeyGreenstein(g, mu); }), g, 1e-6);
    EXPECT_NEAR(henyeyGreensteinMax(g), henyeyGreenstein(g, g >= 0 ? 1.0 : -1.0), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Asymmetries, HenyeyGreenstein, ::testing::Values(-0.8, -0.3, 0.0, 0.5, 0.9));

TEST(HenyeyGreensteinConvention, ForwardScatteringGlowsLookingIntoTheLight) {
    EXPECT_NEAR(henyeyGreenstein(0, 0.3), 1 / (4 * kPi), 1e-15);
    auto grid = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.05), openvdb::Vec3d(-1.1),
                                     openvdb::Vec3d(1.1), test::blobDensity);
    const LoadedVolume v = test::loadThroughFile(grid, "blob-phase.vdb");
    auto meanRed = [&](double g) {
        RenderSettings s;
        s.camera.eye = Vec3(0, 0, 4);
        s.camera.lookat = Vec3(0, 0, 0);
        s.camera.width = 32;
        s.camera.height = 24;
        s.medium.g = g;
        // The light is behind the volume, straight ahead of the camera: dir = ω = -z.
        s.lights = {DirectionalLightSpec{Vec3(0, 0, -1), Rgb(1.0)}};
        const Image img = renderImage(s, *v.medium, {}).image;
        double sum = 0;
        for (std::size_t i = 0; i < img.values.size(); i += 4) sum += img.values[i];
        return sum;
    };
    const double forward = meanRed(0.8), backward = meanRed(-0.8);
    // p(1) / p(-1) = ((1 + g)/(1 − g))³ = 729 for g = 0.8; the cone of view directions
    // around the axis lowers it, but forward must still be far brighter.
    EXPECT_GT(forward, 20 * backward);
}

}  // namespace
}  // namespace vdbmarch
