#include "vdbmarch/engine/field/BrickCoverage.h"

#include <algorithm>

#include "vdbmarch/core/Saturating.h"

namespace vdbmarch {

std::uint64_t coveredBrickCount(const VoxelBox& voxels) {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) {
        const std::int64_t from = brickFloor(voxels.lo[a] - 1), to = brickFloor(voxels.hi[a]);
        n = saturatingMul(n, std::uint64_t((to - from) / kBrickSize + 1));
    }
    return n;
}

std::vector<BrickMap::Occupied> mergeCoveredBricks(std::vector<BrickMap::Occupied> out) {
    using Occupied = BrickMap::Occupied;
    const BrickOrigin none = unusedBrickSlot();
    out.erase(std::remove_if(out.begin(), out.end(), [&](const Occupied& b) { return b.origin == none; }), out.end());
    std::sort(out.begin(), out.end(), [](const Occupied& a, const Occupied& b) { return a.origin < b.origin; });
    std::size_t w = 0;
    for (std::size_t r = 0; r < out.size(); ++r) {
        if (w > 0 && out[w - 1].origin == out[r].origin) {
            for (int a = 0; a < 3; ++a) {
                out[w - 1].lo[a] = std::min(out[w - 1].lo[a], out[r].lo[a]);
                out[w - 1].hi[a] = std::max(out[w - 1].hi[a], out[r].hi[a]);
            }
        } else {
            out[w++] = out[r];
        }
    }
    out.resize(w);
    return out;
}

std::vector<BrickOrigin> originsOf(const std::vector<BrickMap::Occupied>& covered) {
    std::vector<BrickOrigin> out(covered.size());
    for (std::size_t i = 0; i < covered.size(); ++i) out[i] = covered[i].origin;
    return out;
}

}  // namespace vdbmarch
