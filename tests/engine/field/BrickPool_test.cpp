/// @file BrickPool_test.cpp
/// The pool of padded bricks (engine/field/BrickPool.h) against OpenVDB's own accessor: every
/// lattice point of every occupied brick and of a margin around them holds the sanitised
/// tree's value; bricks of one value are stored once; past the memory budget the field
/// has no pool and samples the tree, with the same values; the map's slot() is the rank
/// of the brick among its origins.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/LoadedFields.h"
#include "support/ScopedBudget.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/BrickPool.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"

namespace vdbmarch {
namespace {

/// A 128³ active tile of 0.5 (an upper internal node's tile: no leaves) and random detail
/// beside it: leaves across several brick borders, a quarter of their voxels inactive, a NaN and
/// a negative voxel (model.md §1: both count as 0).
openvdb::FloatGrid::Ptr tileAndDetail() {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->tree().addTile(2, openvdb::Coord(0, 0, 0), 0.5f, true);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> value(0.0f, 2.0f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 12; ++j)
            for (int k = 0; k < 17; ++k)
                if (const float v = value(rng); v > 0.5f) acc.setValue(openvdb::Coord(140 + i, -6 + j, 30 + k), v);
    acc.setValue(openvdb::Coord(150, 0, 40), std::nanf(""));
    acc.setValue(openvdb::Coord(151, 0, 40), -1.0f);
    return grid;
}

/// Every lattice point of the map's bricks, their +8 faces and a brick of margin around
/// each: the sampler's voxel() and corners() against the sanitised tree through OpenVDB.
template <class SamplerT>
void expectTreeValues(const SparseField& field, SamplerT& sampler) {
    auto acc = field.grid().getConstAccessor();
    std::uint64_t checked = 0, mismatched = 0;
    for (const BrickOrigin& o : field.bricks())
        for (int i = -1; i <= kBrickSize; ++i)
            for (int j = -1; j <= kBrickSize; ++j)
                for (int k = -1; k <= kBrickSize; ++k) {
                    const int x = o[0] + i, y = o[1] + j, z = o[2] + k;
                    float v[8];
                    sampler.corners(x, y, z, v);
                    for (int c = 0; c < 8; ++c) {
                        const float ref = acc.getValue(openvdb::Coord(x + ((c >> 2) & 1), y + ((c >> 1) & 1), z + (c & 1)));
                        mismatched += v[c] != ref ? 1 : 0;
                    }
                    mismatched += sampler.voxel(x, y, z) != acc.getValue(openvdb::Coord(x, y, z)) ? 1 : 0;
                    checked += 9;
                }
    EXPECT_GT(checked, 1000000u);
    EXPECT_EQ(mismatched, 0u) << "of " << checked << " values";
}

TEST(BrickPool, HoldsTheTreesValuesAtEveryLatticePoint) {
    const LoadedVolume v = test::loadThroughFile(tileAndDetail(), "pool-values.vdb");
    const SparseField& field = test::sparseOf(v);
    ASSERT_TRUE(field.usesBrickMap());
    ASSERT_FALSE(field.pool().empty());
    // The loader sanitised the NaN and the negative voxel to 0 in the tree the pool read.
    EXPECT_EQ(field.grid().tree().getValue(openvdb::Coord(150, 0, 40)), 0.0f);
    auto sampler = field.sampler();
    expectTreeValues(field, sampler);
}

TEST(BrickPool, StoresBricksOfOneValueOnce) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->tree().addTile(2, openvdb::Coord(0, 0, 0), 0.5f, true);  // voxels [0, 127]³
    const LoadedVolume v = test::loadThroughFile(grid, "pool-tile.vdb");
    const SparseField& field = test::sparseOf(v);
    // Covered bricks: origins −8 … 120 per axis (the cells [−1, 127]), 17³. Those whose
    // 9³ points all lie in the tile (origins 0 … 112, 15³) hold 0.5 alone and share one
    // stored brick; each of the others holds 0 and 0.5 and is stored on its own.
    ASSERT_EQ(field.bricks().size(), 17u * 17u * 17u);
    EXPECT_EQ(field.pool().storedBricks(), 17u * 17u * 17u - 15u * 15u * 15u + 1u);
    EXPECT_EQ(field.pool().bytes(), field.pool().storedBricks() * BrickPool::kValues * sizeof(float) +
                                        17u * 17u * 17u * (sizeof(std::uint32_t) + sizeof(float)));
    auto sampler = field.sampler();
    expectTreeValues(field, sampler);
}

TEST(BrickPool, PastTheBudgetTheFieldSamplesItsTree) {
    // The map (a few KiB) fits 1 MiB; the pool (about 1500 bricks of 2.9 KiB) does not.
    const LoadedVolume v = [] {
        const test::ScopedBudget small("1M");
        return test::loadThroughFile(tileAndDetail(), "pool-budget.vdb");
    }();
    const SparseField& field = test::sparseOf(v);
    ASSERT_TRUE(field.usesBrickMap());
    EXPECT_TRUE(field.pool().empty());
    // Only the uniform densities, a float per occupied brick (UniformBrick_test.cpp).
    EXPECT_TRUE(field.pool().hasUniformDensities());
    EXPECT_EQ(field.pool().bytes(), field.bricks().size() * sizeof(float));
    auto sampler = field.sampler();
    expectTreeValues(field, sampler);
}

TEST(BrickPool, SlotIsTheRankAmongTheMapsOrigins) {
    const std::vector<BrickOrigin> bricks = {{{-16, 0, 8}}, {{0, 0, 0}}, {{0, 8, 0}}, {{24, -8, 64}}, {{0, 0, 8}}};
    const BrickMap map(bricks);
    const std::vector<BrickOrigin> origins = map.origins();
    ASSERT_EQ(origins.size(), bricks.size());
    for (std::size_t s = 0; s < origins.size(); ++s) EXPECT_EQ(map.slot(origins[s]), std::int64_t(s));
    // Inside the map's box but unoccupied, and outside it on every side.
    for (const BrickOrigin& none : std::vector<BrickOrigin>{
             {{-8, 0, 0}}, {{8, 0, 0}}, {{-24, 0, 8}}, {{32, 0, 0}}, {{0, -16, 0}}, {{0, 16, 0}}, {{0, 0, 72}}})
        EXPECT_EQ(map.slot(none), -1);
    EXPECT_EQ(BrickMap().slot({{0, 0, 0}}), -1);
}

}  // namespace
}  // namespace vdbmarch
