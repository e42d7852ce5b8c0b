/// @file ColorGrid_test.cpp
/// Colour grids (model.md §8: σs ⊙ c, the rest absorbed, σt unchanged) through the
/// binary: a constant colour on the density's voxels scales the image per channel,
/// fringe included (the interpolation is renormalised over active colour voxels), in
/// both of its spellings (a vec3 grid, three scalar grids); a front-lit slab of two
/// colours against its closed form; the shared Houdini `Cd` grid read through the loader
/// against OpenVDB's own accessor, its non-zero background where no colour voxel is.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli/ExrPixels.h"
#include "support/SharedData.h"
#include "vdbmarch/engine/field/openvdb/ColorField.h"

namespace vdbmarch {
namespace {

using test::q;

/// A grid of type GridT with `c` on the active voxels of `density` (its topology and transform).
template <class GridT>
typename GridT::Ptr constantOn(const openvdb::FloatGrid& density, const typename GridT::ValueType& c,
                               const std::string& name) {
    auto grid = GridT::create(std::make_shared<typename GridT::TreeType>(density.tree(), typename GridT::ValueType(0),
                                                                        openvdb::TopologyCopy()));
    grid->setName(name);
    grid->setTransform(density.transform().copy());
    for (auto it = grid->beginValueOn(); it; ++it) it.setValue(c);
    return grid;
}

auto colorOn(const openvdb::FloatGrid& d, const openvdb::Vec3s& c, const std::string& name) {
    return constantOn<openvdb::Vec3SGrid>(d, c, name);
}
auto channelOn(const openvdb::FloatGrid& d, float c, const std::string& name) {
    return constantOn<openvdb::FloatGrid>(d, c, name);
}

TEST(ColorGrid, AConstantColourScalesTheImagePerChannelFringeIncluded) {
    test::CliScratch dir;
    openvdb::initialize();
    auto density = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.05), openvdb::Vec3d(-1.1),
                                        openvdb::Vec3d(1.1), test::blobDensity);
    density->setName("density");
    const float c[3] = {0.2f, 0.5f, 0.9f};
    const std::string vdb = dir.file("cd.vdb");
    openvdb::io::File(vdb).write({density, colorOn(*density, openvdb::Vec3s(c[0], c[1], c[2]), "Cd"),
                                  channelOn(*density, c[0], "color_r"), channelOn(*density, c[1], "color_g"),
                                  channelOn(*density, c[2], "color_b")});
    const std::string base = q(vdb) + " --res 40x24 --sigma-s 3 --sigma-a 0.5 --g 0.4 ";
    const std::vector<float> plain = test::renderRgb(base);
    const std::vector<float> vec = test::renderRgb(base + "--color-grid Cd");
    const std::vector<float> split = test::renderRgb(base + "--color-grid color_r,color_g,color_b");
    ASSERT_EQ(plain.size(), vec.size());
    double lit = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
        const double expected = double(plain[i]) * c[i % 3];
        EXPECT_NEAR(vec[i], expected, 2e-6 * expected + 1e-9) << "pixel " << i / 3 << " channel " << i % 3;
        lit += plain[i];
    }
    EXPECT_GT(lit, 1.0) << "the blob must be lit for this to say anything";
    EXPECT_EQ(vec, split) << "a vec3 grid and three scalar grids of the same values are the same colour";
}

TEST(ColorGrid, AFrontLitSlabOfTwoColoursIsTheClosedForm) {
    test::CliScratch dir;
    openvdb::initialize();
    auto density = openvdb::FloatGrid::create();
    density->setName("density");
    density->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    density->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), 1.0f, true);
    const openvdb::Vec3s c1(1.0f, 0.5f, 0.2f), c2(0.1f, 0.8f, 0.4f);
    auto cd = colorOn(*density, c2, "Cd");
    cd->tree().fill(openvdb::CoordBBox(openvdb::Coord(0, 0, 8), openvdb::Coord(15)), c1, true);
    const std::string vdb = dir.file("slab.vdb");
    openvdb::io::File(vdb).write({density, cd});
    // Looking down −z at x = y = 0.75, lit along the ray from the camera's side: at depth s
    // both the camera ray and the shadow ray have e^{−σt s}; the first 0.8 is c1, the
    // next 0.8 c2. L = σs E p(−1) / (2 σt) [c1 (1 − e^{−2σt 0.8}) + c2 (e^{−2σt 0.8} − e^{−2σt 1.6})].
    const double sigmaS = 1, sigmaT = 1.5, E = 2, p = 1 / (4 * M_PI);
    const std::vector<float> px = test::renderRgb(q(vdb) + " --res 1x1 --fov 0.001 --eye 0.75,0.75,5 --lookat "
                                                  "0.75,0.75,0.75 --interpolation nearest --step 0.1 --spp 16 "
                                                  "--sigma-s 1 --sigma-a 0.5 --light 0,0,1,2 --min-transmittance 0 "
                                                  "--color-grid Cd");
    const double a = std::exp(-2 * sigmaT * 0.8), b = std::exp(-2 * sigmaT * 1.6);
    for (int ch = 0; ch < 3; ++ch) {
        const double L = sigmaS * E * p / (2 * sigmaT) * (c1[ch] * (1 - a) + c2[ch] * (a - b));
        EXPECT_NEAR(px[std::size_t(ch)] / L, 1.0, 3e-3) << "channel " << ch;
    }
}

TEST(ColorGrid, TheSharedHoudiniCdReadsAsOpenVdbReadsItWithItsBackgroundOutside) {
    const std::string shared = test::sharedVdb("houdini16.5_Cd_vec3s_nonzero_background.vdb");
    if (!std::filesystem::exists(shared)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << shared;
    openvdb::initialize();
    openvdb::io::File in(shared);
    in.open();
    auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(in.readGrid("Cd"));
    in.close();
    ASSERT_TRUE(cd);
    ASSERT_EQ(cd->background(), openvdb::Vec3s(1, 1, 1));
    // A density over a box wider than the colour's sphere, on the same transform.
    auto density = openvdb::FloatGrid::create();
    density->setName("density");
    density->setTransform(cd->transform().copy());
    density->tree().fill(openvdb::CoordBBox(openvdb::Coord(-15), openvdb::Coord(15)), 1.0f, true);
    test::CliScratch dir;
    const std::string vdb = dir.file("sphere-cd.vdb");
    openvdb::io::File(vdb).write({density, cd});

    const LoadedVolume v = loadVolume(vdb, "density", Interpolation::Trilinear, LevelSetMode::Refuse, {"", "", "Cd"});
    ASSERT_TRUE(v.color);
    const auto acc = cd->getConstAccessor();
    auto clamped = [](float x) { return std::isfinite(x) ? std::clamp(double(x), 0.0, 1.0) : 0.0; };
    for (int ch = 0; ch < 3; ++ch) {
        ColorChannel::Sampler s(v.color->channels[std::size_t(ch)]);
        const auto& w2i = v.color->channels[std::size_t(ch)].worldToIndex();
        auto atIndex = [&](const openvdb::Vec3d& p) { return s.at(w2i.apply(Vec3(p.x() * 0.1, p.y() * 0.1, p.z() * 0.1))); };
        int checked = 0;
        for (auto it = cd->cbeginValueOn(); it && checked < 500; ++it, ++checked) {
            const openvdb::Coord ijk = it.getCoord();
            EXPECT_NEAR(atIndex(ijk.asVec3d()), clamped(it.getValue()[ch]), 1e-6) << ijk;
        }
        // Where no colour voxel is near, the (clamped) background: white.
        EXPECT_DOUBLE_EQ(atIndex(openvdb::Vec3d(14.5, 0.25, -3.5)), 1.0);
        // Between voxels: trilinear weights renormalised over the active corners, by hand
        // from OpenVDB's accessor.
        for (const openvdb::Vec3d p : {openvdb::Vec3d(11.3, 2.6, -1.2), openvdb::Vec3d(-4.5, 9.7, 5.1),
                                       openvdb::Vec3d(0.25, 0.5, 0.75)}) {
            const openvdb::Coord base(int(std::floor(p.x())), int(std::floor(p.y())), int(std::floor(p.z())));
            double sum = 0, weights = 0;
            for (int n = 0; n < 8; ++n) {
                const openvdb::Coord q = base.offsetBy(n >> 2, (n >> 1) & 1, n & 1);
                if (!acc.isValueOn(q)) continue;
                const double fx = p.x() - base.x(), fy = p.y() - base.y(), fz = p.z() - base.z();
                const double w = ((n >> 2) ? fx : 1 - fx) * (((n >> 1) & 1) ? fy : 1 - fy) * ((n & 1) ? fz : 1 - fz);
                sum += w * clamped(acc.getValue(q)[ch]);
                weights += w;
            }
            EXPECT_NEAR(atIndex(p), weights > 0 ? sum / weights : 1.0, 1e-6) << p;
        }
    }
    // And it renders, coloured: the channels' ratios differ from the uncoloured image's.
    const std::string base = q(vdb) + " --res 32x18 ";
    const std::vector<float> plain = test::renderRgb(base), coloured = test::renderRgb(base + "--color-grid Cd");
    double sp[3] = {0, 0, 0}, sc[3] = {0, 0, 0};
    for (std::size_t i = 0; i < plain.size(); ++i) {
        sp[i % 3] += plain[i];
        sc[i % 3] += coloured[i];
    }
    EXPECT_GT(sp[0], 0);
    EXPECT_GT(std::abs(sc[0] / sc[2] - sp[0] / sp[2]), 0.01) << sc[0] << " " << sc[2];
}

}  // namespace
}  // namespace vdbmarch
