#include "vdbmarch/engine/field/nanovdb/NanoField.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"

namespace vdbmarch {

namespace {

std::uint64_t brickBoundOf(const NanoFloatTree& tree) {
    std::uint64_t n = saturatingMul(tree.nodeCount(0), kCoverSlotsPerLeaf);
    forEachActiveTile(tree, [&](const VoxelBox& box, float value) {
        if (value != 0.0f) n = saturatingAdd(n, coveredBrickCount(box));
    });
    return n;
}

/// The bricks of the leaves' and tiles' non-zero boxes (BrickCoverage.h), the leaves'
/// in parallel, each in its own slots: the same list for any thread count once merged.
std::vector<BrickMap::Occupied> coveredBricks(const NanoFloatTree& tree, std::uint64_t bound) {
    using Occupied = BrickMap::Occupied;
    std::vector<Occupied> out;
    if (bound <= (std::uint64_t(1) << 26)) out.reserve(bound);
    const std::uint32_t leafCount = tree.nodeCount(0);
    out.resize(std::size_t(leafCount) * kCoverSlotsPerLeaf);
    for (Occupied& b : out) b.origin = unusedBrickSlot();
    const NanoLeaf* leaves = tree.getFirstLeaf();
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, leafCount), [&](const tbb::blocked_range<std::uint32_t>& r) {
        for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
            const VoxelBox box = nonZeroBounds(leaves[i]);
            if (box.empty()) continue;
            std::size_t slot = std::size_t(i) * kCoverSlotsPerLeaf;
            coverBox(box, [&](const Occupied& b) { out[slot++] = b; });
        }
    });
    forEachActiveTile(tree, [&](const VoxelBox& box, float value) {
        if (value != 0.0f) coverBox(box, [&](const Occupied& b) { out.push_back(b); });
    });
    return mergeCoveredBricks(std::move(out));
}

}  // namespace

std::unique_ptr<NanoField> NanoField::over(std::shared_ptr<const std::uint8_t> buffer, const MediumGeometry& geometry) {
    std::unique_ptr<NanoField> field(new NanoField(std::move(buffer), geometry));
    const NanoFloatTree& tree = field->grid().tree();
    // As SparseField's map: the list costs its slots while the map is built, within the budget.
    field->mBrickBound = brickBoundOf(tree);
    const std::uint64_t listBytes = saturatingMul(field->mBrickBound, sizeof(BrickMap::Occupied));
    const std::uint64_t budget = memoryBudgetBytes();
    if (!geometry.indexRangeProblem().empty() || field->mBrickBound > kMaxMapBricks || listBytes > budget) return nullptr;
    const std::vector<BrickMap::Occupied> covered = coveredBricks(tree, field->mBrickBound);
    if (covered.empty()) return field;
    field->mBrickMap = BrickMap(covered, budget - listBytes);
    if (field->mBrickMap.empty()) return nullptr;
    field->mPool = BrickPool::over(
        field->mBrickMap, [&] { return BrickSampler<Leaves>(Leaves(field->grid()), geometry.interpolation); }, budget);
    return field;
}

}  // namespace vdbmarch
