/// @file EarlyTermination_test.cpp
/// model.md §6: a camera ray stops once max_rgb T < min_transmittance. In a box of
/// constant density where each step of h = 0.05 has τ = σt·h = 0.5, T after n steps is
/// e^(−n/2): below 10⁻⁴ after exactly 19 of the 32 steps the box holds. So the ray must
/// take about 19 samples instead of 32 (a renderer that never terminates takes 32), and
/// what it leaves out is bounded by the T it stopped at: the radiance within 10⁻⁴ of
/// the full march's, relatively, and alpha within 10⁻⁴.
#include <gtest/gtest.h>

#include <cmath>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

struct March {
    Image image;
    double samplesPerRay = 0;
};

March march(double minT) {
    static const LoadedVolume box = [] {
        auto grid = test::makeBox(openvdb::Coord(0), openvdb::Coord(15), 1.0f);  // world [-0.05, 1.55]³
        grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
        return test::loadThroughFile(grid, "termination-box.vdb", Interpolation::Nearest);
    }();
    RenderSettings s;
    // Head on and narrow: every ray crosses the box's full depth of 1.6.
    s.camera.eye = Vec3(0.75, 0.75, 40);
    s.camera.lookat = Vec3(0.75, 0.75, 0.75);
    s.camera.fov = 1;
    s.camera.width = 8;
    s.camera.height = 8;
    s.medium.sigma_s = Rgb(8.0);
    s.medium.sigma_a = Rgb(2.0);  // σt = 10: τ = 0.5 a step
    s.render.step = 0.5;          // voxels: h = 0.05
    s.render.interpolation = Interpolation::Nearest;
    s.render.min_transmittance = minT;
    s.render.light_cache = LightCacheMode::Off;
    RenderOptions o;
    o.threads = 2;
    const RenderOutput out = renderImage(s, *box.medium, o);
    return {out.image, double(out.stats.samples) / double(out.stats.cameraRays)};
}

TEST(EarlyTermination, AnOpaqueRayStopsAtTheContractsThreshold) {
    const March full = march(0), cut = march(1e-4);
    std::printf("samples per ray: %.2f without termination, %.2f with min_transmittance 1e-4\n", full.samplesPerRay,
                cut.samplesPerRay);
    EXPECT_GE(full.samplesPerRay, 32);
    EXPECT_LE(cut.samplesPerRay, 19 + 5);  // 19 in the box, and the span's margin before it
    EXPECT_GE(cut.samplesPerRay, 19);
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
            const float *a = full.image.pixel(i, j), *b = cut.image.pixel(i, j);
            for (int c = 0; c < 3; ++c) {
                EXPECT_GT(a[c], 0.01f);
                EXPECT_NEAR(b[c], a[c], 1e-4 * a[c]) << i << "," << j;
            }
            EXPECT_NEAR(b[3], a[3], 1e-4);
        }
}

}  // namespace
}  // namespace vdbmarch
