/// @file InfoValues_test.cpp
/// What `info` says about a grid's values through the binary: the range and mean of its
/// active values and the optical depth across it at the σ given (flags or a scene file)
/// against their closed forms for a constant box, the --density-scale advice for a medium
/// far too thin, and a file with a grid OpenVDB cannot read listed whole, that grid
/// marked unreadable, and still rendered.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;
using test::q;

/// A 10×4×20-voxel box of density 0.5 (voxels 0.25 wide) beside an empty and a colour grid.
std::string boxFile(test::CliScratch& dir) {
    openvdb::initialize();
    auto box = test::makeBox(Coord(0), Coord(9, 3, 19), 0.5f);
    box->setTransform(openvdb::math::Transform::createLinearTransform(0.25));
    box->setName("density");
    box->setSaveFloatAsHalf(true);  // 0.5 is exact in half
    auto cd = openvdb::Vec3SGrid::create();
    cd->setName("Cd");
    cd->tree().setValue(Coord(1), openvdb::Vec3s(1, 0, 0));
    const std::string path = dir.file("box.vdb");
    openvdb::io::File f(path);
    f.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    f.write({box, cd});
    return path;
}

TEST(InfoValues, RangeMeanAndOpticalDepthAreTheClosedFormsAtTheGivenSigma) {
    test::CliScratch dir;
    const std::string vdb = boxFile(dir);
    // τ = max(σa + σs) · scale · mean · cbrt(N · v³) = 3 · 2 · 0.5 · cbrt(800 / 64).
    const double across = std::cbrt(800.0 * 0.25 * 0.25 * 0.25), tau = 3.0 * 2.0 * 0.5 * across;
    std::string out, err;
    ASSERT_EQ(test::runCli("info " + q(vdb) + " --json --sigma-a 1 --sigma-s 2,1,0.5 --density-scale 2", &out, &err), 0)
        << err;
    const auto j = nlohmann::json::parse(out);
    const auto& d = j.at("grids").at(0);
    EXPECT_TRUE(d.at("default").get<bool>());
    EXPECT_EQ(d.at("values").at("min").get<double>(), 0.5);
    EXPECT_EQ(d.at("values").at("max").get<double>(), 0.5);
    EXPECT_EQ(d.at("values").at("mean").get<double>(), 0.5);
    EXPECT_EQ(d.at("values").at("non_finite").get<int>(), 0);
    EXPECT_NEAR(d.at("optical_depth").at("tau").get<double>(), tau, 1e-12 * tau);
    EXPECT_NEAR(d.at("optical_depth").at("across").get<double>(), across, 1e-12 * across);
    EXPECT_EQ(d.at("optical_depth").at("sigma_t").get<double>(), 3.0);
    // A vector grid has no scalar range; a colour grid no optical depth.
    EXPECT_FALSE(j.at("grids").at(1).contains("values"));
    EXPECT_FALSE(j.at("grids").at(1).contains("optical_depth"));

    // A scene file's medium, the flags over it; the text says the same.
    const std::string scene = dir.file("scene.json");
    test::writeFile(scene, R"({"medium": {"sigma_s": 4, "density_scale": 0.5}})");
    ASSERT_EQ(test::runCli("info " + q(vdb) + " --scene " + q(scene), &out, &err), 0) << err;
    EXPECT_NE(out.find("values 0.5 .. 0.5, mean 0.5 (active)"), std::string::npos) << out;
    EXPECT_NE(out.find(fmt::format("optical depth ~ {:.3g} across", 4 * 0.5 * 0.5 * across)), std::string::npos) << out;
    EXPECT_NE(out.find("density (float as half, fog volume), looks like density, rendered by default"),
              std::string::npos) << out;
}

TEST(InfoValues, AMediumFarTooThinGetsTheDensityScaleThatGivesTauTwo) {
    test::CliScratch dir;
    const std::string vdb = boxFile(dir);
    const double tau = 1e-3 * 0.5 * std::cbrt(800.0 / 64);
    std::string out, err;
    ASSERT_EQ(test::runCli("info " + q(vdb) + " --sigma-s 1e-3", &out, &err), 0) << err;
    EXPECT_NE(out.find(fmt::format("--density-scale {:.3g} would give tau ~ 2", 2 / tau)), std::string::npos) << out;
    // The render says the same once its frame is written.
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --sigma-s 1e-3 --res 16x8 -o " + q(dir.file("thin.exr")), &out, &err),
              0) << err;
    EXPECT_NE(err.find(fmt::format("--density-scale {:.3g} would give tau ~ 2", 2 / tau)), std::string::npos) << err;
    // Bad σ is a usage error, as for a render.
    const test::CliRun bad = test::runGuarded("info " + q(vdb) + " --sigma-s -1", 30);
    EXPECT_EQ(bad.code, 2);
    EXPECT_TRUE(test::isOneErrorLine(bad.err));
}

TEST(InfoValues, AGridOpenVdbCannotReadIsListedAsUnreadableAndTheRestStillRenders) {
    test::CliScratch dir;
    const std::string vdb = boxFile(dir);
    // The colour grid's tree type renamed to one OpenVDB does not register (a newer
    // library's type, say): OpenVDB's io::File refuses a file holding it.
    std::string bytes = test::readFile(vdb);
    const std::size_t at = bytes.find("Tree_vec3s_5_4_3");
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, 16, "Tree_vec3q_5_4_3");
    test::writeFile(vdb, bytes);

    std::string out, err;
    ASSERT_EQ(test::runCli("info " + q(vdb), &out, &err), 0) << err;
    EXPECT_NE(out.find("values 0.5 .. 0.5"), std::string::npos) << out;
    EXPECT_NE(out.find("unreadable: grid type Tree_vec3q_5_4_3 is not one OpenVDB"), std::string::npos) << out;
    EXPECT_NE(err.find("vdbmarch: warning: " + vdb + ": grid 'Cd' cannot be read"), std::string::npos) << err;
    EXPECT_EQ(test::lineCount(err), 1) << err;

    const std::string exr = dir.file("box.exr");
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 16x8 -o " + q(exr), &out, &err), 0) << err;
    EXPECT_TRUE(std::ifstream(exr).good());
    // Asking for the unreadable grid is an input error naming it.
    const test::CliRun named = test::runGuarded("render " + q(vdb) + " --color-grid Cd --res 16x8 -o " +
                                                q(dir.file("cd.exr")), 30);
    EXPECT_EQ(named.code, 3) << named.err;
    EXPECT_TRUE(test::isOneErrorLine(named.err));
}

}  // namespace
}  // namespace vdbmarch
