// Size arithmetic at the int32 and uint64 limits (issue #5 item 4): lattice sizes never
// wrap, budgets refuse what cannot be allocated, index boxes near the limits are refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

#include "support/ScopedBudget.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"

namespace vdbmarch {
namespace {

constexpr int kIntMin = std::numeric_limits<int>::min();
constexpr int kIntMax = std::numeric_limits<int>::max();

MediumGeometry box(std::array<int, 3> lo, std::array<int, 3> hi, std::uint64_t active = 2) {
    MediumGeometry g;
    g.activeLo = lo;
    g.activeHi = hi;
    g.activeVoxels = active;
    g.setSupport(Interpolation::Trilinear);
    return g;
}

/// Runs `f` with VDBMARCH_MEMORY_BUDGET set to `value`, restoring the previous state.
template <class F>
void withBudget(const char* value, F&& f) {
    const test::ScopedBudget budget(value);
    f();
}

TEST(LatticeSize, SaturatingArithmetic) {
    EXPECT_EQ(saturatingMul(0, kSaturated), 0u);
    EXPECT_EQ(saturatingMul(kSaturated, 1), kSaturated);
    EXPECT_EQ(saturatingMul(std::uint64_t(1) << 32, std::uint64_t(1) << 31), std::uint64_t(1) << 63);
    EXPECT_EQ(saturatingMul(std::uint64_t(1) << 32, std::uint64_t(1) << 32), kSaturated);
    EXPECT_EQ(saturatingAdd(kSaturated - 1, 1), kSaturated);
    EXPECT_EQ(saturatingAdd(kSaturated - 1, 2), kSaturated);
    EXPECT_EQ(saturatingAdd(3, 4), 7u);
}

TEST(LatticeSize, LatticeOfTwoFarVoxelsDoesNotWrap) {
    // Voxels at 0 and 4194301: 2²² lattice points per axis, 2⁶⁶ in all, which once wrapped to 0.
    const MediumGeometry g = box({0, 0, 0}, {4194301, 4194301, 4194301});
    EXPECT_EQ(g.latticeDims()[0], std::int64_t(1) << 22);
    EXPECT_EQ(g.densePointCount(), kSaturated);
    EXPECT_EQ(denseCopyBytes(g), kSaturated);
    const TraversalChoice c = chooseTraversal(g, Traversal::Auto);
    EXPECT_FALSE(c.dense) << c.reason;
    EXPECT_GE(c.occupancy, 0.0);
    EXPECT_LT(c.occupancy, 1e-18);
}

TEST(LatticeSize, LatticeSpanningTheWholeIntRange) {
    // b − a + 3 overflows int past 2³¹; in 64 bits it is exact.
    const MediumGeometry g = box({kIntMin, 0, 0}, {kIntMax, 0, 0});
    EXPECT_EQ(g.latticeDims()[0], (std::int64_t(1) << 32) + 2);
    EXPECT_EQ(g.latticeLo()[0], std::int64_t(kIntMin) - 1);
    EXPECT_EQ(g.densePointCount(), ((std::uint64_t(1) << 32) + 2) * 9);
    // 4 bytes a point, 1 a cell (occupancy), 1 a brick of 8³ cells, and 4 a brick of the
    // index-space bricks' table (ceil(points / 8) + 1 per axis, a bound).
    const std::uint64_t points = ((std::uint64_t(1) << 32) + 2) * 9, cells = ((std::uint64_t(1) << 32) + 1) * 4;
    const std::uint64_t bricks = (((std::uint64_t(1) << 32) + 1 + 7) / 8) * 1 * 1;
    const std::uint64_t uniform = 4 * (((std::uint64_t(1) << 29) + 1) + 1) * 2 * 2;
    EXPECT_EQ(denseCopyBytes(g), points * 4 + cells + bricks + uniform);
}

TEST(LatticeSize, DenseCopyBytesOfASmallBox) {
    const MediumGeometry g = box({0, 0, 0}, {9, 6, 4});  // lattice 12 x 9 x 7, cells 11 x 8 x 6
    EXPECT_EQ(g.densePointCount(), 12u * 9 * 7);
    EXPECT_EQ(denseCopyBytes(g), 12u * 9 * 7 * 4 + 11 * 8 * 6 + 2 * 1 * 1 + 4 * 3 * 3 * 2);
}

TEST(LatticeSize, IndexBoxesNearTheIntLimitsAreRefused) {
    constexpr int m = MediumGeometry::kIndexMargin;
    EXPECT_TRUE(box({0, 0, 0}, {10, 10, 10}).indexRangeProblem().empty());
    EXPECT_TRUE(box({kIntMin + m, -5, 0}, {kIntMin + m + 10, 5, 1}).indexRangeProblem().empty());
    EXPECT_TRUE(box({0, 0, kIntMax - m - 10}, {1, 1, kIntMax - m}).indexRangeProblem().empty());
    for (const auto& g : {box({kIntMin, 0, 0}, {kIntMin + 3, 0, 0}), box({0, kIntMin + m - 1, 0}, {0, 0, 0}),
                          box({0, 0, 0}, {0, 0, kIntMax}), box({0, 0, kIntMax - m}, {0, 0, kIntMax - m + 1})}) {
        const std::string why = g.indexRangeProblem();
        EXPECT_NE(why.find("32-bit index limits"), std::string::npos) << why;
    }
}

TEST(LatticeSize, ForcedDenseCopyOverTheBudgetIsAUsageError) {
    const MediumGeometry far = box({0, 0, 0}, {4194301, 4194301, 4194301});
    try {
        chooseTraversal(far, Traversal::Dda);
        FAIL() << "a 2^66-point dense copy was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage) << e.what();
        const std::string m = e.what();
        EXPECT_NE(m.find("4194304x4194304x4194304"), std::string::npos) << m;
        EXPECT_NE(m.find("bytes"), std::string::npos) << m;
        EXPECT_NE(m.find("memory budget"), std::string::npos) << m;
    }
    // A small copy fits alone but not beside a light cache that fills the budget.
    withBudget("1M", [] {
        const MediumGeometry small = box({0, 0, 0}, {20, 20, 20}, 21 * 21 * 21);  // 23³ points: 55 KiB
        EXPECT_TRUE(chooseTraversal(small, Traversal::Dda).dense);
        EXPECT_TRUE(chooseTraversal(small, Traversal::Auto).dense);
        EXPECT_THROW(chooseTraversal(small, Traversal::Dda, 1u << 20), Error);
        EXPECT_FALSE(chooseTraversal(small, Traversal::Auto, 1u << 20).dense);
        const MediumGeometry big = box({0, 0, 0}, {70, 70, 70}, 71 * 71 * 71);  // 73³ points: 1.9 MiB
        try {
            chooseTraversal(big, Traversal::Dda);
            FAIL() << "a dense copy over a 1 MiB budget was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.exitCode(), 2);
            const std::string m = e.what();
            EXPECT_NE(m.find(std::to_string(denseCopyBytes(big)) + " bytes"), std::string::npos) << m;
            EXPECT_NE(m.find("1048576 bytes"), std::string::npos) << m;
        }
        EXPECT_FALSE(chooseTraversal(big, Traversal::Auto).dense);
    });
}

TEST(LatticeSize, DenseFieldRejectsValuesThatDoNotMatchItsLattice) {
    const MediumGeometry g = box({0, 0, 0}, {1, 1, 1});  // 4³ points
    EXPECT_NO_THROW(DenseField(g, std::vector<float>(64, 0.0f)));
    EXPECT_THROW(DenseField(g, std::vector<float>(0)), std::length_error);
    EXPECT_THROW(DenseField(box({0, 0, 0}, {4194301, 4194301, 4194301}), std::vector<float>(0)),
                 std::length_error);
}

}  // namespace
}  // namespace vdbmarch
