// The light cache's bricks: every 8³-cell brick whose cells can hold density, no other.
#include <gtest/gtest.h>

#include <random>

#include "vdbmarch/medium/BrickCover.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;

TEST(BrickCover, AVoxelReachesTheCellsOnBothSidesOfIt) {
    openvdb::FloatTree inside(0.0f);
    inside.setValueOn(Coord(3, 3, 3), 1.0f);  // cells [2, 3]: all in the brick at 0
    EXPECT_EQ(densityBricks(inside), (std::vector<BrickOrigin>{{{0, 0, 0}}}));
    openvdb::FloatTree corner(0.0f);
    corner.setValueOn(Coord(0, 0, 8), 1.0f);  // cells [-1, 0] x [-1, 0] x [7, 8]
    const std::vector<BrickOrigin> want{{{-8, -8, 0}}, {{-8, -8, 8}}, {{-8, 0, 0}}, {{-8, 0, 8}},
                                        {{0, -8, 0}},  {{0, -8, 8}},  {{0, 0, 0}},  {{0, 0, 8}}};
    EXPECT_EQ(densityBricks(corner), want);
    EXPECT_GE(densityBrickBound(corner), want.size());
}

TEST(BrickCover, ZeroVoxelsAndEmptyLeavesGiveNoBricks) {
    openvdb::FloatTree tree(0.0f);
    tree.setValueOn(Coord(100, 0, 0), 0.0f);
    tree.setValueOff(Coord(200, 0, 0), 0.0f);
    EXPECT_TRUE(densityBricks(tree).empty());
}

TEST(BrickCover, TilesCoverTheirWholeBox) {
    openvdb::FloatTree tree(0.0f);
    tree.addTile(1, Coord(8, 8, 8), 0.5f, true);  // voxels [8, 15]: cells [7, 15]
    const auto b = densityBricks(tree);
    EXPECT_EQ(b.size(), 8u);
    EXPECT_EQ(b.front(), (BrickOrigin{{0, 0, 0}}));
    EXPECT_EQ(b.back(), (BrickOrigin{{8, 8, 8}}));
    tree.addTile(2, Coord(128, 0, 0), 0.5f, true);  // 128³: 17 x 17 x 17 bricks, from 120
    EXPECT_EQ(densityBricks(tree).size(), 8u + 17u * 17u * 17u);
    EXPECT_GE(densityBrickBound(tree), 8u + 17u * 17u * 17u);
}

TEST(BrickCover, RandomTreesAgreeWithBruteForce) {
    std::mt19937_64 rng(11);
    std::uniform_int_distribution<int> coord(-60, 60);
    for (int t = 0; t < 10; ++t) {
        openvdb::FloatTree tree(0.0f);
        for (int n = 0; n < 30; ++n) tree.setValueOn(Coord(coord(rng), coord(rng), coord(rng)), 1.0f);
        std::vector<BrickOrigin> want;
        for (auto v = tree.cbeginValueOn(); v; ++v)
            for (int c = 0; c < 8; ++c) {
                const Coord cell = v.getCoord().offsetBy(-((c >> 2) & 1), -((c >> 1) & 1), -(c & 1));
                want.push_back({{cell.x() & ~7, cell.y() & ~7, cell.z() & ~7}});
            }
        std::sort(want.begin(), want.end());
        want.erase(std::unique(want.begin(), want.end()), want.end());
        EXPECT_EQ(densityBricks(tree), want) << "tree " << t;
    }
}

}  // namespace
}  // namespace vdbmarch
