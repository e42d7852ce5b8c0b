/// @file UniformBrick_test.cpp
/// Uniform bricks (engine/field/UniformBrick.h): every sampler — the brick pool's table,
/// the tree read brick by brick (no map, under a tiny memory budget), the dense copy's
/// table — names the same bricks with the same value, and those are exactly the bricks
/// whose 9³ lattice points hold one positive value as OpenVDB's accessor reads them.
#include <gtest/gtest.h>

#include <map>

#include "support/LoadedFields.h"
#include "support/ScopedBudget.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;

/// [0, 31]³ of 0.5 (an 8³ tile of the lower internal node and leaves) but one voxel of
/// 0.5001; a leaf of 0.25 whose upper neighbours' first planes are 0 (not uniform: its
/// lattice includes them); [96, 104]³ of 0.75 (the leaf at 96 uniform, its planes too).
openvdb::FloatGrid::Ptr uniformAndNot() {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->tree().addTile(1, Coord(0, 0, 0), 0.5f, true);
    auto acc = grid->getAccessor();
    auto fill = [&](const Coord& lo, const Coord& hi, float v) {
        for (int i = lo.x(); i <= hi.x(); ++i)
            for (int j = lo.y(); j <= hi.y(); ++j)
                for (int k = lo.z(); k <= hi.z(); ++k)
                    if (!(i < 8 && j < 8 && k < 8 && i >= 0 && j >= 0 && k >= 0)) acc.setValue(Coord(i, j, k), v);
    };
    fill(Coord(0), Coord(31), 0.5f);
    acc.setValue(Coord(20, 20, 20), 0.5001f);
    fill(Coord(64), Coord(71), 0.25f);
    fill(Coord(96), Coord(104), 0.75f);
    return grid;
}

/// Each brick origin in [−16, 112]³ with its expected uniform density, from the accessor.
std::map<BrickOrigin, float> expected(const openvdb::FloatGrid& grid) {
    auto acc = grid.getConstAccessor();
    std::map<BrickOrigin, float> out;
    for (int x = -16; x <= 112; x += 8)
        for (int y = -16; y <= 112; y += 8)
            for (int z = -16; z <= 112; z += 8) {
                const float v = acc.getValue(Coord(x, y, z));
                bool same = true;
                for (int i = 0; i <= 8 && same; ++i)
                    for (int j = 0; j <= 8 && same; ++j)
                        for (int k = 0; k <= 8 && same; ++k) same = acc.getValue(Coord(x + i, y + j, z + k)) == v;
                out[{{x, y, z}}] = same && v > 0 ? v : 0.0f;
            }
    return out;
}

template <class SamplerT>
void expectSame(SamplerT& sampler, const std::map<BrickOrigin, float>& want, const char* what) {
    int mismatched = 0;
    for (const auto& [o, v] : want)
        for (const BrickOrigin cell : {o, BrickOrigin{{o[0] + 7, o[1] + 3, o[2] + 5}}}) {  // any cell of the brick
            const float got = sampler.uniformDensity(cell[0], cell[1], cell[2]);
            if (got != v) {
                ADD_FAILURE() << what << ": brick " << o[0] << "," << o[1] << "," << o[2] << " gives " << got
                              << ", want " << v;
                if (++mismatched > 5) return;
            }
        }
}

TEST(UniformBrick, EverySamplerNamesTheBricksTheAccessorDoes) {
    auto grid = uniformAndNot();
    const LoadedVolume pooled = test::loadThroughFile(grid, "uniform-pool.vdb");
    const LoadedVolume tree = [&] {
        const test::ScopedBudget small("4K");
        return test::loadThroughFile(grid, "uniform-tree.vdb");
    }();
    const std::map<BrickOrigin, float> want = expected(test::sparseOf(pooled).grid());
    int uniform = 0;
    for (const auto& [o, v] : want) uniform += v > 0;
    // By hand: the 27 bricks at origins 0, 8, 16 per axis but (16, 16, 16), and (96, 96, 96).
    ASSERT_EQ(uniform, 27);
    EXPECT_EQ(want.at({{96, 96, 96}}), 0.75f);
    EXPECT_EQ(want.at({{64, 64, 64}}), 0.0f);

    ASSERT_TRUE(test::sparseOf(pooled).usesBrickMap());
    ASSERT_TRUE(test::sparseOf(pooled).pool().hasUniformDensities());
    auto poolSampler = test::sparseOf(pooled).sampler();
    expectSame(poolSampler, want, "pool");

    ASSERT_FALSE(test::sparseOf(tree).usesBrickMap());
    auto treeSampler = test::sparseOf(tree).sampler();
    expectSame(treeSampler, want, "tree");

    const auto dense = densify(test::sparseOf(pooled));
    auto denseSampler = dense->sampler();
    expectSame(denseSampler, want, "dense copy");
}

}  // namespace
}  // namespace vdbmarch
