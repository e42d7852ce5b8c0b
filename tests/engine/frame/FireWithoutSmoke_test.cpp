/// @file FireWithoutSmoke_test.cpp
/// model.md §8: with an empty density grid the medium is the emission's support alone
/// (flame before smoke). The loader hands over no density field; the engine marches the
/// emission's spans. A 32³ box of emission e = 0.5 (voxel 0.05, nearest: 1.6 world units
/// deep) seen head-on at emission scale s = 3 gives L = s·e·D = 2.4 and, with nothing to
/// absorb, T = 1 (alpha 0), in the beauty, the emission layer and the deep samples alike.
#include <gtest/gtest.h>

#include <string>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/film/DeepBand.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/film/DeepPixel.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

constexpr double kDistance = 10, kCentre = 0.775, kDepth = 1.6;  // the box: world [-0.025, 1.575]³
constexpr double kScale = 3, kEmission = 0.5;

LoadedVolume fireAlone(bool withFlame) {
    auto density = openvdb::FloatGrid::create();
    density->setName("density");
    auto flame = withFlame ? test::makeBox(openvdb::Coord(0), openvdb::Coord(31), float(kEmission))
                           : openvdb::FloatGrid::create();
    flame->setName("flame");
    flame->setTransform(openvdb::math::Transform::createLinearTransform(0.05));
    const std::string path = test::writeVdb(withFlame ? "fire-alone.vdb" : "fire-none.vdb", {density, flame});
    return loadVolume(path, "density", Interpolation::Nearest, LevelSetMode::Refuse, ExtraGridNames{"flame", "", ""});
}

RenderSettings headOn() {
    RenderSettings s;
    s.camera.eye = Vec3(kCentre, kCentre, kCentre + kDistance);
    s.camera.lookat = Vec3(kCentre);
    s.camera.fov = 2;
    s.camera.width = s.camera.height = 3;  // the centre pixel's ray runs along −z through the centre
    s.medium.sigma_a = Rgb(2.0);           // nothing to absorb: there is no density
    s.medium.emission_scale = kScale;
    s.render.interpolation = Interpolation::Nearest;
    s.background = Rgb(0.0);
    return s;
}

TEST(FireWithoutSmoke, TheEmissionRendersAloneOverNoDensity) {
    const LoadedVolume v = fireAlone(true);
    ASSERT_FALSE(v.medium);
    ASSERT_TRUE(v.emission);
    EXPECT_FALSE(v.empty());
    EXPECT_EQ(v.fields().density, nullptr);
    RenderSettings s = headOn();
    RenderOptions o;
    o.threads = 3;
    o.layers.emission = true;
    o.layers.transmittance = true;
    std::vector<DeepSample> centre;
    o.deep = [&](const DeepBand& band) {
        std::size_t at = 0;
        for (int j = 0; j < band.rows; ++j)
            for (int i = 0; i < band.width; ++i) {
                const std::uint32_t n = band.counts[std::size_t(j * band.width + i)];
                if (band.y + j == 1 && band.x + i == 1)
                    centre.assign(band.samples.begin() + long(at), band.samples.begin() + long(at + n));
                at += n;
            }
    };
    const Image img = renderImage(s, v.fields(), o).image;
    const double expected = kScale * kEmission * kDepth;
    const float* p = img.pixel(1, 1);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c] / expected, 1.0, 1e-5) << c;
    EXPECT_EQ(p[3], 0.0f);  // T = 1
    const int e = img.channelIndex("emission.R"), t = img.channelIndex("transmittance.R");
    ASSERT_GE(e, 0);
    ASSERT_GE(t, 0);
    EXPECT_EQ(p[e], p[0]);  // the whole pixel is the emission
    EXPECT_EQ(p[t], 1.0f);
    ASSERT_FALSE(centre.empty());
    double r = 0;
    for (const DeepSample& d : centre) {
        r += d.r;
        EXPECT_EQ(d.a, 0.0f);
        // Within the emission's box, to a step (half a voxel: segments end at steps).
        EXPECT_GE(d.z, kDistance - 0.8 - 0.025);
        EXPECT_LE(d.zBack, kDistance + 0.8 + 0.025);
    }
    EXPECT_NEAR(r / expected, 1.0, 1e-5);
    // The default camera frames the emission's box (model.md §4 over §8's union).
    RenderSettings framed = headOn();
    framed.camera.eye.reset();
    framed.camera.lookat.reset();
    resolveCamera(framed.camera, v.fields());
    for (double x : {framed.camera.lookat->x, framed.camera.lookat->y, framed.camera.lookat->z})
        EXPECT_NEAR(x, kCentre, 1e-12);
}

TEST(FireWithoutSmoke, WithTheEmissionEmptyTooTheFrameIsTheBackground) {
    const LoadedVolume v = fireAlone(false);
    EXPECT_TRUE(v.empty());
    RenderSettings s = headOn();
    s.background = Rgb(0.25);
    const Image img = renderImage(s, v.fields(), RenderOptions{}).image;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(img.pixel(1, 1)[c], 0.25f);
}

}  // namespace
}  // namespace vdbmarch
