// The light cache's and the brick map's bricks: every 8³-cell brick whose cells can hold
// density, no other, and (coveredBricks) the box of each brick's cells that can.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "vdbmarch/engine/field/openvdb/BrickCover.h"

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

TEST(BrickCover, CoveredBricksBoxTheCellsTheirVoxelsReach) {
    openvdb::FloatTree tree(0.0f);
    tree.setValueOn(Coord(3, 4, 5), 1.0f);  // cells [2, 3] x [3, 4] x [4, 5] of the brick at 0
    tree.setValueOn(Coord(8, 6, 5), 1.0f);  // cells [7, 8] x ...: 7 in brick 0, 0 in brick 8
    const auto b = coveredBricks(tree);
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(b[0].origin, (BrickOrigin{{0, 0, 0}}));
    EXPECT_EQ(b[0].lo, (std::array<std::int8_t, 3>{{2, 3, 4}}));  // the union of both voxels' cells
    EXPECT_EQ(b[0].hi, (std::array<std::int8_t, 3>{{7, 6, 5}}));
    EXPECT_EQ(b[1].origin, (BrickOrigin{{8, 0, 0}}));
    EXPECT_EQ(b[1].lo, (std::array<std::int8_t, 3>{{0, 5, 4}}));
    EXPECT_EQ(b[1].hi, (std::array<std::int8_t, 3>{{0, 6, 5}}));
}

TEST(BrickCover, CoveredBoxesHoldEveryCellWithANonZeroCorner) {
    // Brute force: each non-zero voxel's eight cells lie in their brick's box; the bricks
    // are densityBricks' in the same order.
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int> coord(-40, 40);
    openvdb::FloatTree tree(0.0f);
    for (int n = 0; n < 200; ++n) tree.setValueOn(Coord(coord(rng), coord(rng), coord(rng)), 1.0f);
    tree.addTile(1, Coord(48, 48, 48), 0.5f, true);
    const auto covered = coveredBricks(tree);
    const auto origins = densityBricks(tree);
    ASSERT_EQ(covered.size(), origins.size());
    for (std::size_t i = 0; i < covered.size(); ++i) ASSERT_EQ(covered[i].origin, origins[i]);
    auto check = [&](const Coord& cell) {
        const BrickOrigin o{{cell.x() & ~7, cell.y() & ~7, cell.z() & ~7}};
        const auto it = std::lower_bound(covered.begin(), covered.end(), o,
                                         [](const BrickMap::Occupied& b, const BrickOrigin& x) { return b.origin < x; });
        ASSERT_TRUE(it != covered.end() && it->origin == o);
        for (int a = 0; a < 3; ++a) {
            EXPECT_LE(it->lo[a], cell[a] - o[a]);
            EXPECT_GE(it->hi[a], cell[a] - o[a]);
        }
    };
    for (auto v = tree.cbeginValueOn(); v; ++v) {
        openvdb::CoordBBox box;
        v.getBoundingBox(box);
        for (int x = box.min().x() - 1; x <= box.max().x(); ++x)
            for (int y = box.min().y() - 1; y <= box.max().y(); ++y)
                for (int z = box.min().z() - 1; z <= box.max().z(); ++z) check(Coord(x, y, z));
    }
}

}  // namespace
}  // namespace vdbmarch
