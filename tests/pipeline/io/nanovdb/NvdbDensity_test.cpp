/// @file NvdbDensity_test.cpp
/// A .nvdb's density read natively (NvdbDensity.h, model.md §11): sanitised in place as
/// model.md §1 says (checked voxel by voxel against the rule and against the .vdb loader's
/// copy of the same grid), and which grids are not read natively but decoded into OpenVDB
/// — with, for the one too large for a brick map, its pixels against the closed form.
#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <limits>
#include <string>

#include "support/LoadedFields.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;

/// Every value §1 reads as 0, in leaves and in tiles of both internal levels, beside
/// values it keeps; a background of 2.
openvdb::FloatGrid::Ptr hostileGrid() {
    auto grid = openvdb::FloatGrid::create(2.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    auto acc = grid->getAccessor();
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k) acc.setValue(Coord(i, j, k), 0.5f + 0.01f * float(i + j + k));
    acc.setValue(Coord(1, 1, 1), std::numeric_limits<float>::quiet_NaN());
    acc.setValue(Coord(2, 1, 1), std::numeric_limits<float>::infinity());
    acc.setValue(Coord(3, 1, 1), -0.3f);
    acc.setValueOff(Coord(4, 1, 1), 5.0f);  // inactive, of a value
    auto& tree = grid->tree();
    tree.addTile(1, Coord(16, 0, 0), std::numeric_limits<float>::quiet_NaN(), true);
    tree.addTile(1, Coord(24, 0, 0), -1.0f, true);
    tree.addTile(1, Coord(32, 0, 0), 7.0f, false);  // inactive tile
    tree.addTile(1, Coord(40, 0, 0), 0.75f, true);
    tree.addTile(2, Coord(128, 0, 0), 0.25f, true);  // 128³ voxels
    return grid;
}

TEST(NvdbDensity, SanitisesInPlaceAsModelMdSection1AndTheVdbLoaderSay) {
    const auto grid = hostileGrid();
    const LoadedVolume vdb = loadVolume(test::writeVdb("hostile.vdb", {grid}), "", Interpolation::Trilinear);
    const LoadedVolume nvdb = loadVolume(test::writeNvdb("hostile.nvdb", {grid}, "-z -c full"), "", Interpolation::Trilinear);
    const NanoField* nano = test::nanoOf(nvdb);
    ASSERT_NE(nano, nullptr);
    // The rule itself, value by value.
    auto s = nano->sampler();
    EXPECT_EQ(s.voxel(0, 0, 0), 0.5f);
    EXPECT_EQ(s.voxel(1, 1, 1), 0.0f);   // NaN
    EXPECT_EQ(s.voxel(2, 1, 1), 0.0f);   // +Inf
    EXPECT_EQ(s.voxel(3, 1, 1), 0.0f);   // negative
    EXPECT_EQ(s.voxel(4, 1, 1), 0.0f);   // inactive
    EXPECT_EQ(s.voxel(5, 1, 1), 0.5f + 0.07f);
    EXPECT_EQ(s.voxel(17, 3, 3), 0.0f);  // NaN tile
    EXPECT_EQ(s.voxel(25, 3, 3), 0.0f);  // negative tile
    EXPECT_EQ(s.voxel(33, 3, 3), 0.0f);  // inactive tile
    EXPECT_EQ(s.voxel(41, 3, 3), 0.75f);
    EXPECT_EQ(s.voxel(200, 100, 50), 0.25f);
    EXPECT_EQ(s.voxel(-50, 3, 3), 0.0f);  // the background of 2 reads as 0
    EXPECT_EQ(s.voxel(10, 3, 3), 0.0f);
    // What the report says, and every voxel, as the .vdb loader's copy has them.
    const LoadReport &a = vdb.report, &b = nvdb.report;
    EXPECT_EQ(b.nonFinite, 3u);  // the NaN and Inf voxels and the NaN tile
    EXPECT_EQ(b.negative, 2u);
    EXPECT_EQ(a.nonFinite, b.nonFinite);
    EXPECT_EQ(a.negative, b.negative);
    EXPECT_EQ(a.background, b.background);
    EXPECT_EQ(a.max, b.max);
    EXPECT_NEAR(a.mean, b.mean, 1e-12 * a.mean);
    EXPECT_EQ(a.warnings, b.warnings);
    const MediumGeometry &ga = vdb.medium->geometry(), &gb = nvdb.medium->geometry();
    EXPECT_EQ(ga.activeLo, gb.activeLo);
    EXPECT_EQ(ga.activeHi, gb.activeHi);
    EXPECT_EQ(ga.activeVoxels, gb.activeVoxels);
    auto sparse = test::sparseOf(vdb).sampler();
    for (int i = -2; i < 50; ++i)
        for (int j = -2; j < 10; ++j)
            for (int k = -2; k < 10; ++k) ASSERT_EQ(s.voxel(i, j, k), sparse.voxel(i, j, k)) << i << "," << j << "," << k;
}

TEST(NvdbDensity, OnlyFloatFogGridsOfItsOwnAreReadNatively) {
    auto grid = hostileGrid();
    // A quantised grid, a double grid and a level set read as fog: decoded into OpenVDB.
    const LoadedVolume fp16 = loadVolume(test::writeNvdb("q.nvdb", {grid}, "--fp16"), "", Interpolation::Trilinear);
    EXPECT_EQ(test::nanoOf(fp16), nullptr);
    EXPECT_NO_THROW(test::sparseOf(fp16));
    auto dbl = openvdb::DoubleGrid::create(0.0);
    dbl->setName("density");
    dbl->tree().setValue(Coord(1, 2, 3), 0.5);
    const LoadedVolume d = loadVolume(test::writeNvdb("d.nvdb", {dbl}), "", Interpolation::Trilinear);
    EXPECT_EQ(test::nanoOf(d), nullptr);
    EXPECT_EQ(test::sparseOf(d).sampler().voxel(1, 2, 3), 0.5f);
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0), 0.1f);
    sphere->setName("ls");
    const LoadedVolume ls = loadVolume(test::writeNvdb("ls.nvdb", {sphere}), "ls", Interpolation::Trilinear,
                                       LevelSetMode::Fog);
    EXPECT_EQ(test::nanoOf(ls), nullptr);
    EXPECT_EQ(test::sparseOf(ls).sampler().voxel(0, 0, 0), 1.0f);  // inside the sphere: fog 1
    // The density's grid named as the emission too: one SparseField shared by both roles.
    const LoadedVolume shared = loadVolume(test::writeNvdb("shared.nvdb", {grid}), "density", Interpolation::Trilinear,
                                           LevelSetMode::Refuse, ExtraGridNames{"density", "", ""});
    EXPECT_EQ(test::nanoOf(shared), nullptr);
    EXPECT_EQ(static_cast<const DensityField*>(shared.emission.get()), shared.medium.get());
}

TEST(NvdbDensity, AGridPastABrickMapRendersAsASparseFieldAndAsTheClosedFormSays) {
    // A root tile of 4096³ voxels: 512³ bricks, past kMaxMapBricks, so the density is the
    // OpenVDB tree walked by its HDDA. Without lights a pixel is the background through T,
    // and T = exp(−σt·ρ·L) over the ray's chord L through the cube.
    const double rho = 0.002, voxel = 0.01;
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    grid->tree().addTile(3, Coord(0), float(rho), true);
    const LoadedVolume v = loadVolume(test::writeNvdb("huge.nvdb", {grid}), "", Interpolation::Trilinear);
    EXPECT_EQ(test::nanoOf(v), nullptr);
    ASSERT_NO_THROW(test::sparseOf(v));
    EXPECT_EQ(v.medium->geometry().activeVoxels, std::uint64_t(4096) * 4096 * 4096);
    RenderSettings s;
    s.camera.eye = Vec3(20.48, 20.48, 80);
    s.camera.lookat = Vec3(20.48, 20.48, 0);
    s.camera.width = 9;
    s.camera.height = 9;
    s.camera.fov = 10;
    s.lights.clear();
    s.background = Rgb(1.0);
    s.medium.sigma_a = Rgb(1.0);
    s.medium.sigma_s = Rgb(0.0);
    const RenderOutput out = renderImage(s, v.fields(), RenderOptions{});
    // The centre pixel's ray runs down the z axis through the whole cube: ρ over the 4095
    // voxel lengths between the first and last voxel centres, and the trilinear ramp to 0
    // over the voxel beyond each (ρ/2 each): ∫ρ = 4096·ρ voxel lengths.
    const double T = std::exp(-rho * 4096 * voxel);
    EXPECT_NEAR(out.image.pixel(4, 4)[0], T, 1e-4);
}

}  // namespace
}  // namespace vdbmarch
