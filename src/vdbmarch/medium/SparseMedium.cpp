#include "vdbmarch/medium/SparseMedium.h"

namespace vdbmarch {

SparseMedium::SparseMedium(openvdb::FloatGrid::ConstPtr grid, const MediumGeometry& geometry)
    : mGrid(std::move(grid)), mGeometry(geometry) {
    // The brick list costs 20 bytes a brick while the map is built: only below a bound,
    // and only for an index box the renderer accepts (brick origins are int). The map
    // answers every span; the tree's HDDA is built only where it does not.
    if (mGeometry.indexRangeProblem().empty() && densityBrickBound(mGrid->tree()) <= kMaxMapBricks)
        mBrickMap = BrickMap(coveredBricks(mGrid->tree()));
    if (mBrickMap.empty()) mHdda.emplace(mGrid->tree());
}

}  // namespace vdbmarch
