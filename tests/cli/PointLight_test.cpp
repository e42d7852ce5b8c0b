/// @file PointLight_test.cpp
/// Point lights through the binary (model.md §2, scene.md `type: point`): a homogeneous
/// box lit from the side against a quadrature of the image equation written here (I / r²,
/// the shadow chord to the light, the camera ray's transmittance), with both shadow
/// estimators; a far point light against the directional light it approaches; a point
/// light beside a directional one is their sum; the light cache steps aside with a -v line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli/ExrPixels.h"
#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// Voxels [0, 15]³ of density 1 at voxel size 0.1: with nearest interpolation the medium
/// is the world box [−0.05, 1.55]³.
std::string writeBox(const test::CliScratch& dir) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create();
    grid->setName("density");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), 1.0f, true);
    const std::string path = dir.file("box.vdb");
    openvdb::io::File(path).write({grid});
    return path;
}

std::vector<float> render(const std::string& args, std::string* err = nullptr) { return test::renderRgb(args, err); }

// The camera looks down −z through x = y = 0.75 (one pixel, a 0.001° field); the light
// sits 2 units to the side of the box centre. Inside the box at height z the light is
// r = √(4 + (0.75 − z)²) away and its shadow ray leaves through the x = 1.55 face after
// 0.8 / (2 / r) = 0.4 r. So L = ∫ σs · e^{−σt (1.55 − z)} · I / (4π r²) · e^{−σt 0.4 r} dz.
TEST(PointLight, ABoxLitFromTheSideMatchesTheImageEquation) {
    test::CliScratch dir;
    const std::string box = writeBox(dir);
    const double sigmaS = 0.5, sigmaT = 1.0, intensity = 10;
    double reference = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double z = -0.05 + (i + 0.5) * 1.6 / n;
        const double r2 = 4 + (0.75 - z) * (0.75 - z), r = std::sqrt(r2);
        reference += sigmaS * std::exp(-sigmaT * (1.55 - z)) * intensity / (4 * M_PI * r2) * std::exp(-sigmaT * 0.4 * r);
    }
    reference *= 1.6 / n;
    const std::string common = q(box) + " --res 1x1 --fov 0.001 --eye 0.75,0.75,5 --lookat 0.75,0.75,0.75 "
                               "--interpolation nearest --sigma-s 0.5 --sigma-a 0.5 --step 0.1 --spp 4 "
                               "--point-light 2.75,0.75,0.75,10 --min-transmittance 0";
    for (const char* estimator : {"exact", "lattice --shadow-step 0.25"}) {
        const std::vector<float> px = render(common + " --shadow-estimator " + estimator);
        ASSERT_EQ(px.size(), 3u);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c] / reference, 1.0, 3e-3) << estimator << " channel " << c;
    }
    // The same light twice as far (and four times as intense) from outside the medium's
    // reach is not the same image: 1/r² is not the only factor (the chord grows too).
    const std::vector<float> doubled = render(q(box) + " --res 1x1 --fov 0.001 --eye 0.75,0.75,5 "
                                              "--lookat 0.75,0.75,0.75 --interpolation nearest --sigma-s 0.5 "
                                              "--sigma-a 0.5 --point-light 4.75,0.75,0.75,40");
    EXPECT_GT(std::abs(doubled[0] / reference - 1), 0.02);
}

TEST(PointLight, AFarPointLightIsTheDirectionalLightItApproaches) {
    test::CliScratch dir;
    const std::string box = writeBox(dir);
    // Along dir = normalize(0.3, 0.8, 0.52) from the box centre, 10⁵ units away, with
    // I = E · R²: over the box, the direction turns by ~10⁻⁵ and I / r² varies by ~10⁻⁵.
    const double R = 1e5, len = std::sqrt(0.09 + 0.64 + 0.2704);
    const double px = 0.75 + R * 0.3 / len, py = 0.75 + R * 0.8 / len, pz = 0.75 + R * 0.52 / len;
    const std::string base = q(box) + " --res 24x16 --sigma-s 2 --g 0.3 ";
    const std::vector<float> directional = render(base + "--light 0.3,0.8,0.52,3");
    char light[160];
    std::snprintf(light, sizeof light, "--point-light %.17g,%.17g,%.17g,%.17g", px, py, pz, 3 * R * R);
    const std::vector<float> point = render(base + light);
    ASSERT_EQ(directional.size(), point.size());
    double num = 0, den = 0;
    for (std::size_t i = 0; i < point.size(); ++i) {
        num += (point[i] - directional[i]) * (point[i] - directional[i]);
        den += directional[i] * directional[i];
    }
    ASSERT_GT(den, 0);
    EXPECT_LT(std::sqrt(num / den), 1e-3);
}

TEST(PointLight, BesideADirectionalLightItAddsAndTheLightCacheStepsAside) {
    test::CliScratch dir;
    const std::string box = writeBox(dir);
    const std::string base = q(box) + " --res 24x16 --sigma-s 2 ";
    const std::vector<float> sun = render(base + "--light 0.3,0.8,0.52,3 --light-cache off");
    const std::vector<float> bulb = render(base + "--point-light -1,2,1,20,10,5 --light-cache off");
    std::string err;
    const std::vector<float> both = render(base + "--light 0.3,0.8,0.52,3 --point-light -1,2,1,20,10,5 "
                                                  "--light-cache on -v",
                                           &err);
    EXPECT_TRUE(contains(err, "light cache not used: a point light's shadow rays end at the light")) << err;
    ASSERT_EQ(both.size(), sun.size());
    for (std::size_t i = 0; i < both.size(); ++i)
        EXPECT_NEAR(both[i], sun[i] + bulb[i], 1e-6 * (1 + std::abs(both[i]))) << i;
    // A point light without its fields, or with a negative intensity, is a usage error.
    test::writeFile(dir.file("s.json"), R"({"lights": [{"type": "point", "intensity": 3}]})");
    EXPECT_EQ(test::runCli("render " + q(box) + " --scene " + q(dir.file("s.json")) + " -o " + q(dir.file("x.exr")),
                           nullptr, &err),
              2);
    EXPECT_TRUE(contains(err, "without 'position'")) << err;
    EXPECT_EQ(test::runCli("render " + q(box) + " --point-light 0,0,0,-1 -o " + q(dir.file("x.exr")), nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "negative intensity")) << err;
}

}  // namespace
}  // namespace vdbmarch
