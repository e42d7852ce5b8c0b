#include "vdbmarch/engine/field/nanovdb/NanoDensify.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/engine/field/dense/DenseLattice.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"

namespace vdbmarch {

std::unique_ptr<DenseField> densify(const NanoField& nano) {
    DenseLattice lattice(nano.geometry());
    const NanoFloatTree& tree = nano.grid().tree();
    const NanoLeaf* leaves = tree.getFirstLeaf();
    // Leaves write disjoint voxels, so they fill the array in parallel.
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, tree.nodeCount(0)), [&](const tbb::blocked_range<std::uint32_t>& r) {
        for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
            const NanoLeaf& leaf = leaves[i];
            const nanovdb::Coord o = leaf.origin();
            for (std::uint32_t n = 0; n < NanoLeaf::SIZE; ++n)
                if (leaf.valueMask().isOn(n))
                    lattice.store(o[0] + std::int64_t(n >> 6), o[1] + std::int64_t((n >> 3) & 7),
                                  o[2] + std::int64_t(n & 7), leaf.data()->mValues[n]);
        }
    });
    forEachActiveTile(tree, [&](const VoxelBox& box, float value) {
        // 64-bit loop counters: a tile ending at INT_MAX must not overflow `++x`.
        for (std::int64_t x = box.lo[0]; x <= box.hi[0]; ++x)
            for (std::int64_t y = box.lo[1]; y <= box.hi[1]; ++y)
                for (std::int64_t z = box.lo[2]; z <= box.hi[2]; ++z) lattice.store(x, y, z, value);
    });
    return std::move(lattice).field();
}

}  // namespace vdbmarch
