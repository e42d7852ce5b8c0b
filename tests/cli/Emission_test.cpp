/// @file Emission_test.cpp
/// Emission and blackbody (model.md §8) through the binary, against closed forms: a box
/// that emits and absorbs (L = s (1 − e^{−σD}) / σ per channel), emission with σt = 0
/// (L = s D), emission where the density is 0 from a grid of another voxel size (and the
/// default camera framing the union of both), a temperature grid's blackbody colour
/// against the tests' own Planck integration, and the early-termination bound; then
/// HDDA against dense DDA and one thread against two (consistency only) and the errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "cli/ExrPixels.h"
#include "cli/PipelineTestSupport.h"
#include "support/ReferenceBlackbody.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// A box of `value` on voxels [lo, hi]³ of a `voxel`-sized grid named `name`, offset by
/// `shift` world units along x.
openvdb::FloatGrid::Ptr box(const std::string& name, double voxel, int lo, int hi, float value, double shift = 0) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create();
    grid->setName(name);
    auto xform = openvdb::math::Transform::createLinearTransform(voxel);
    xform->postTranslate(openvdb::Vec3d(shift, 0, 0));
    grid->setTransform(xform);
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(lo), openvdb::Coord(hi)), value, true);
    return grid;
}

std::string write(const test::CliScratch& dir, const openvdb::GridPtrVec& grids) {
    const std::string path = dir.file("fire.vdb");
    openvdb::io::File(path).write(grids);
    return path;
}

// One pixel looking down −z through x = y = 0.75: with nearest interpolation the box of
// voxels [0, 15]³ at 0.1 is the world box [−0.05, 1.55]³, so the ray's path in it is
// D = 1.6, 160 whole steps of 0.01 (step 0.1 voxel): the step sum of D is exact.
const std::string kPixel = " --res 1x1 --fov 0.001 --eye 0.75,0.75,5 --lookat 0.75,0.75,0.75 "
                           "--interpolation nearest --step 0.1 --min-transmittance 0 ";

TEST(Emission, AnEmittingAbsorbingBoxIsTheClosedForm) {
    test::CliScratch dir;
    const std::string vdb = write(dir, {box("density", 0.1, 0, 15, 1.0f)});
    const double s = 2, D = 1.6, sigma[3] = {0.5, 1.0, 2.0};
    const std::vector<float> px =
        test::renderRgb(q(vdb) + kPixel + "--emission-grid density --emission-scale 2 --sigma-a 0.5,1,2 --sigma-s 0");
    ASSERT_EQ(px.size(), 3u);
    for (int c = 0; c < 3; ++c) {
        const double L = s * (1 - std::exp(-sigma[c] * D)) / sigma[c];
        EXPECT_NEAR(px[std::size_t(c)] / L, 1.0, 1e-5) << "channel " << c;
    }
    // σt = 0: the source alone, L = s D, and a colour: L = s D C.
    const std::vector<float> clear = test::renderRgb(q(vdb) + kPixel + "--emission-grid density --emission-scale 2 "
                                                     "--emission-color 1,0.5,0.25 --sigma-a 0 --sigma-s 0");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(clear[std::size_t(c)] / (s * D * (c == 0 ? 1 : c == 1 ? 0.5 : 0.25)), 1.0, 1e-5);
    // Density 0.5 scales the source and the absorption alike: L = s·0.5 (1 − e^{−σ 0.5 D}) / (σ 0.5).
    const std::string half = write(dir, {box("density", 0.1, 0, 15, 0.5f)});
    const std::vector<float> thin = test::renderRgb(q(half) + kPixel + "--emission-grid density --sigma-a 1 --sigma-s 0");
    EXPECT_NEAR(thin[0] / (1 - std::exp(-0.5 * D)), 1.0, 1e-5);
}

TEST(Emission, FireWhereTheDensityIsZeroFromAGridOfAnotherVoxelSize) {
    test::CliScratch dir;
    // The density sits away from the ray (x in [2.95, 3.35]); the emission grid, voxels
    // [0, 31]³ at 0.05, is the world box [−0.025, 1.575]³: D = 1.6 at e = 0.5, and the
    // step is 0.1 of the finer voxel (0.005), 320 whole steps.
    const std::string vdb =
        write(dir, {box("density", 0.1, 0, 3, 1.0f, 3.0), box("heat", 0.05, 0, 31, 0.5f)});
    const std::vector<float> px = test::renderRgb(q(vdb) + kPixel + "--emission-grid heat --emission-scale 3");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[std::size_t(c)] / (3 * 0.5 * 1.6), 1.0, 1e-5) << c;

    // The default camera frames the union of both media's boxes (model.md §8): the lookat
    // is the centre of [−0.025, 3.35] × [−0.05, 1.575] × [−0.05, 1.575].
    const std::string exr = dir.file("framed.exr");
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 32x18 --interpolation nearest --emission-grid heat -o " + q(exr),
                           nullptr, &err),
              0)
        << err;
    const auto scene = nlohmann::json::parse(test::readRawExr(exr).scene);
    const auto lookat = scene["camera"]["lookat"];
    EXPECT_NEAR(lookat[0].get<double>(), (-0.025 + 3.35) / 2, 1e-9);
    EXPECT_NEAR(lookat[1].get<double>(), (-0.05 + 1.575) / 2, 1e-9);
    EXPECT_NEAR(lookat[2].get<double>(), (-0.05 + 1.575) / 2, 1e-9);
    EXPECT_EQ(scene["medium"]["emission_grid"], "heat");
    EXPECT_EQ(scene["medium"]["emission_scale"], 1.0);
}

TEST(Emission, FireWithAnEmptyDensityRendersAlone) {
    test::CliScratch dir;
    // A simulation's first frames: flame before smoke. The empty density adds nothing:
    // L = s e D from the emission grid's box alone (model.md §8, the union of supports),
    // and the default camera frames that box.
    auto empty = openvdb::FloatGrid::create();
    empty->setName("density");
    const std::string vdb = write(dir, {empty, box("heat", 0.05, 0, 31, 0.5f)});
    std::string err;
    const std::vector<float> px =
        test::renderRgb(q(vdb) + kPixel + "--emission-grid heat --emission-scale 3 --sigma-a 2", &err);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[std::size_t(c)] / (3 * 0.5 * 1.6), 1.0, 1e-5) << c;
    EXPECT_TRUE(contains(err, "grid 'density' is empty: the emission renders alone")) << err;
    const std::string exr = dir.file("framed.exr");
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 32x18 --interpolation nearest --emission-grid heat -o " + q(exr),
                           nullptr, &err),
              0)
        << err;
    const auto scene = nlohmann::json::parse(test::readRawExr(exr).scene);
    const auto lookat = scene.at("camera").at("lookat").get<std::vector<double>>();
    for (double v : lookat) EXPECT_NEAR(v, 0.775, 1e-9);
    // Both empty: the background, said once.
    auto flame = openvdb::FloatGrid::create();
    flame->setName("flame");
    const std::string none = write(dir, {empty, flame});
    const std::vector<float> bg = test::renderRgb(q(none) + kPixel + "--emission-grid flame --background 0.25", &err);
    EXPECT_EQ(bg[0], 0.25f);
    EXPECT_TRUE(contains(err, "grid 'density' is empty and so is the emission")) << err;
}

TEST(Emission, ATemperatureGridGivesTheBlackbodyColour) {
    test::CliScratch dir;
    // Emission 0.5 on the box; temperature 2.5 (2500 K at the default scale) over a larger
    // box of its own voxel size, so every sample reads 2.5.
    const std::string vdb = write(dir, {box("density", 0.1, 0, 3, 1.0f, 3.0), box("heat", 0.05, 0, 31, 0.5f),
                                        box("temperature", 0.2, -2, 10, 2.5f)});
    const Rgb B = test::reference(2500);
    for (const char* mode : {"normalized", "physical"}) {
        const double factor = std::string(mode) == "physical" ? std::pow(2.5, 4) : 1.0;
        const std::vector<float> px = test::renderRgb(q(vdb) + kPixel + "--emission-grid heat --temperature-grid "
                                                      "temperature --blackbody-mode " + mode);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[std::size_t(c)] / (0.5 * 1.6 * B[c] * factor), 1.0, 2e-3) << mode << c;
    }
    // temperature_scale and _offset: (value − 0.5) · 2000 = 4000 K.
    const Rgb B4 = test::reference(4000);
    const std::vector<float> px = test::renderRgb(q(vdb) + kPixel + "--emission-grid heat --temperature-grid temperature "
                                                  "--temperature-scale 2000 --temperature-offset 0.5");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[std::size_t(c)] / (0.5 * 1.6 * B4[c]), 1.0, 2e-3) << c;
}

TEST(Emission, EarlyTerminationLosesNoMoreThanItsBound) {
    test::CliScratch dir;
    const std::string vdb = write(dir, {box("density", 0.1, 0, 15, 1.0f)});
    // σ = 2, s = 1: T after k steps of 0.01 is e^{−0.02 k}; it first falls below 0.3 at
    // k = 61, where the march stops with L = (1 − e^{−1.22}) / 2.
    const std::string common = q(vdb) + " --res 1x1 --fov 0.001 --eye 0.75,0.75,5 --lookat 0.75,0.75,0.75 "
                                        "--interpolation nearest --step 0.1 --emission-grid density --sigma-a 2 "
                                        "--sigma-s 0 --min-transmittance ";
    const std::vector<float> full = test::renderRgb(common + "0"), cut = test::renderRgb(common + "0.3");
    const double Tstop = std::exp(-1.22);
    EXPECT_NEAR(cut[0] / ((1 - Tstop) / 2), 1.0, 1e-5);
    EXPECT_NEAR(full[0] / ((1 - std::exp(-3.2)) / 2), 1.0, 1e-5);
    // model.md §8: the light lost is at most T · max j · (t1 − t) at the stop.
    const double lost = full[0] - cut[0], bound = Tstop * 1.0 * (1.6 - 0.61);
    EXPECT_GT(lost, 0);
    EXPECT_LE(lost, bound);
}

/// Raw pixels of a render (bit-for-bit comparisons).
std::vector<unsigned char> rawPixels(const std::string& args) {
    test::CliScratch dir;
    const std::string exr = dir.file("o.exr");
    std::string err;
    EXPECT_EQ(test::runCli("render " + args + " -o " + q(exr), nullptr, &err), 0) << err;
    return test::readRawExr(exr).pixels;
}

TEST(Emission, TraversalsAndThreadCountsGiveTheSameBits) {
    test::CliScratch dir;
    // A trilinear blob with a rotated emission grid of another voxel size beside it and a
    // temperature grid: consistency only (both traversals, 1 and 2 threads).
    openvdb::initialize();
    auto density = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.05), openvdb::Vec3d(-1.1),
                                        openvdb::Vec3d(1.1), test::blobDensity);
    density->setName("density");
    auto xf = openvdb::math::Transform::createLinearTransform(0.07);
    xf->postRotate(0.4, openvdb::math::Z_AXIS);
    xf->postTranslate(openvdb::Vec3d(0.6, 0.2, 0));
    auto heat = test::sampleFunction(xf, openvdb::Vec3d(-0.5), openvdb::Vec3d(1.8),
                                     [](const openvdb::Vec3d& p) { return test::blobDensity((p - openvdb::Vec3d(0.7, 0.3, 0)) * 1.6); });
    heat->setName("heat");
    auto temp = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.1), openvdb::Vec3d(-2),
                                     openvdb::Vec3d(2), [](const openvdb::Vec3d& p) { return float(1.5 + 0.5 * p.x()); });
    temp->setName("temperature");
    const std::string vdb = write(dir, {density, heat, temp});
    const std::string base = q(vdb) + " --res 48x27 --spp 2 --emission-grid heat --temperature-grid temperature "
                                      "--emission-scale 4 --sigma-a 0.5,1,1.5 ";
    const auto hdda = rawPixels(base + "--traversal hdda --threads 2");
    EXPECT_FALSE(hdda.empty());
    EXPECT_EQ(hdda, rawPixels(base + "--traversal dda --threads 2"));
    EXPECT_EQ(hdda, rawPixels(base + "--traversal hdda --threads 1"));
}

TEST(Emission, BadRequestsAreOneLineErrors) {
    test::CliScratch dir;
    openvdb::initialize();
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1, 0, 0));
    const std::string vdb = write(dir, {box("density", 0.1, 0, 15, 1.0f), vel});
    const std::string out = " -o " + q(dir.file("x.exr"));
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --temperature-grid density" + out, nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "needs an emission grid")) << err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --emission-grid flame" + out, nullptr, &err), 3);
    EXPECT_TRUE(contains(err, "no grid named 'flame' for the emission grid; grids: density (float")) << err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --emission-grid vel" + out, nullptr, &err), 3);
    EXPECT_TRUE(contains(err, "emission grid 'vel' is vec3s, not a scalar")) << err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --emission-grid density --emission-scale -1" + out, nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "--emission-scale -1 is out of range")) << err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --blackbody-mode bright" + out, nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "is not one of: normalized, physical")) << err;
    test::writeFile(dir.file("s.json"), R"({"medium": {"emission_grid": "density", "emision_scale": 2}})");
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --scene " + q(dir.file("s.json")) + out, nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "did you mean 'emission_scale'")) << err;
    for (const std::string& e : {err}) EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

TEST(Emission, AFinerEmissionGridMakesTheStepFinerAndTheCapHolds) {
    test::CliScratch dir;
    // model.md §8: the step is 0.5 of the finer voxel. One emission voxel of 2e-5 makes it
    // 1e-5 world units, so rays across the 10-unit density box would take some 1.7
    // million samples, over the cap of 2^20: refused before any work, as for the density.
    openvdb::initialize();
    auto heat = openvdb::FloatGrid::create();
    heat->setName("heat");
    heat->setTransform(openvdb::math::Transform::createLinearTransform(2e-5));
    heat->tree().setValue(openvdb::Coord(0), 1.0f);
    const std::string vdb = write(dir, {box("density", 0.1, 0, 99, 1.0f), heat});
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(vdb) + " --emission-grid heat -o " + q(dir.file("x.exr")), nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "samples per ray through the medium")) << err;
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

TEST(Emission, ATemperatureRenderedAsTheDensityIsSaidOnce) {
    test::CliScratch dir;
    const std::string vdb = write(dir, {box("temperature", 0.1, 0, 15, 1.0f)});
    std::string err;
    test::renderRgb(q(vdb) + " --res 16x9", &err);
    EXPECT_TRUE(contains(err, "warning: grid 'temperature' is named like a temperature grid but was rendered as the "
                              "density; for fire, give it as --emission-grid temperature --temperature-grid temperature"))
        << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    // A render that gives the grid its fire role itself is not told.
    test::renderRgb(q(vdb) + " --res 16x9 --emission-grid temperature --temperature-grid temperature", &err);
    EXPECT_FALSE(contains(err, "named like")) << err;
    // An emission grid rendered as smoke is told the one flag it needs, with its article.
    const std::string flames = write(dir, {box("flames", 0.1, 0, 15, 1.0f)});
    test::renderRgb(q(flames) + " --res 16x9", &err);
    EXPECT_TRUE(contains(err, "grid 'flames' is named like an emission grid but was rendered as the density; for "
                              "fire, give it as --emission-grid flames\n")) << err;
}

TEST(Emission, BadValuesInAnyGridAreSanitisedAndATruncatedFileIsOneError) {
    test::CliScratch dir;
    // NaN, +Inf, negative and 1e30 voxels in the emission, temperature and colour grids.
    auto heat = box("heat", 0.05, 0, 31, 0.5f), temp = box("temperature", 0.2, -2, 10, 2.5f);
    for (auto* g : {&heat, &temp}) {
        auto acc = (*g)->getAccessor();
        acc.setValue(openvdb::Coord(3, 3, 3), std::nanf(""));
        acc.setValue(openvdb::Coord(4, 4, 4), INFINITY);
        acc.setValue(openvdb::Coord(5, 5, 5), -7.0f);
    }
    heat->getAccessor().setValue(openvdb::Coord(6, 6, 6), 1e30f);
    auto cd = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    cd->setName("Cd");
    cd->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    cd->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), openvdb::Vec3s(0.5f, 2.0f, -1.0f), true);
    cd->getAccessor().setValue(openvdb::Coord(7, 7, 7), openvdb::Vec3s(std::nanf(""), INFINITY, 0.5f));
    const std::string vdb = write(dir, {box("density", 0.1, 0, 15, 1.0f), heat, temp, cd});
    std::string err;
    const std::vector<float> px = test::renderRgb(q(vdb) + " --res 24x16 --emission-grid heat --temperature-grid "
                                                  "temperature --color-grid Cd", &err);
    for (float v : px) ASSERT_TRUE(std::isfinite(v));
    EXPECT_TRUE(contains(err, "grid 'heat': 2 NaN/Inf values read as 0")) << err;
    EXPECT_TRUE(contains(err, "grid 'temperature': 2 NaN/Inf values read as 0")) << err;
    EXPECT_TRUE(contains(err, "grid 'Cd': 2 NaN/Inf values read as 0")) << err;
    // The same file cut short: one line, exit 3, no output, whichever grid it cuts.
    const std::string whole = test::readFile(vdb);
    for (const double keep : {0.3, 0.6, 0.9}) {
        const std::string cut = dir.file("cut.vdb"), exr = dir.file("cut.exr");
        test::writeFile(cut, whole.substr(0, std::size_t(double(whole.size()) * keep)));
        const int code = test::runCli("render " + q(cut) + " --emission-grid heat --temperature-grid temperature "
                                      "--color-grid Cd -o " + q(exr), nullptr, &err);
        EXPECT_EQ(code, 3) << keep << ": " << err;
        EXPECT_TRUE(test::isOneErrorLine(err)) << err;
        EXPECT_FALSE(std::filesystem::exists(exr));
    }
}

}  // namespace
}  // namespace vdbmarch
