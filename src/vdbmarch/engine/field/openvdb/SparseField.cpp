#include "vdbmarch/engine/field/openvdb/SparseField.h"

#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"

namespace vdbmarch {

SparseField::SparseField(openvdb::FloatGrid::ConstPtr grid, const MediumGeometry& geometry)
    : DensityField(geometry), mGrid(std::move(grid)) {
    // The brick list costs 20 bytes a slot while the map is built: only below a bound,
    // within the memory budget (the map itself too, beside the list), and only for an
    // index box the renderer accepts (brick origins are int). The map answers every span;
    // the tree's HDDA is built only where it does not (the same pixels, more slowly).
    const std::uint64_t bound = densityBrickBound(mGrid->tree());
    const std::uint64_t listBytes = saturatingMul(bound, sizeof(BrickMap::Occupied));
    const std::uint64_t budget = memoryBudgetBytes();
    if (mGeometry.indexRangeProblem().empty() && bound <= kMaxMapBricks && listBytes <= budget)
        mBrickMap = BrickMap(coveredBricks(mGrid->tree()), budget - listBytes);
    if (mBrickMap.empty()) {
        mHdda.emplace(mGrid->tree());
        return;
    }
    mPool = BrickPool::over(
        mBrickMap, [&] { return BrickSampler<Leaves>(Leaves(mGrid->tree()), mGeometry.interpolation); }, budget);
}

}  // namespace vdbmarch
