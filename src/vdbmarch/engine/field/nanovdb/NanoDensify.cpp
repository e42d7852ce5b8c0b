#include "vdbmarch/engine/field/nanovdb/NanoDensify.h"

#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"

namespace vdbmarch {

std::unique_ptr<DenseField> densify(const NanoField& nano) {
    const MediumGeometry& g = nano.geometry();
    const std::array<std::int64_t, 3> lo = g.latticeLo(), dim = g.latticeDims();
    const std::uint64_t points = g.densePointCount();
    if (points == kSaturated || points > std::numeric_limits<std::size_t>::max() / sizeof(float))
        throw std::length_error("dense copy: lattice too large");
    std::vector<float> values(std::size_t(points), 0.0f);
    // 64-bit offsets: a coordinate minus the lattice origin cannot overflow.
    auto store = [&](std::int64_t x, std::int64_t y, std::int64_t z, float v) {
        values[(std::size_t(x - lo[0]) * std::size_t(dim[1]) + std::size_t(y - lo[1])) * std::size_t(dim[2]) +
               std::size_t(z - lo[2])] = v;
    };
    const NanoFloatTree& tree = nano.grid().tree();
    const NanoLeaf* leaves = tree.getFirstLeaf();
    // Leaves write disjoint voxels, so they fill the array in parallel.
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, tree.nodeCount(0)), [&](const tbb::blocked_range<std::uint32_t>& r) {
        for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
            const NanoLeaf& leaf = leaves[i];
            const nanovdb::Coord o = leaf.origin();
            for (std::uint32_t n = 0; n < NanoLeaf::SIZE; ++n)
                if (leaf.valueMask().isOn(n))
                    store(o[0] + std::int64_t(n >> 6), o[1] + std::int64_t((n >> 3) & 7), o[2] + std::int64_t(n & 7),
                          leaf.data()->mValues[n]);
        }
    });
    forEachActiveTile(tree, [&](const VoxelBox& box, float value) {
        // 64-bit loop counters: a tile ending at INT_MAX must not overflow `++x`.
        for (std::int64_t x = box.lo[0]; x <= box.hi[0]; ++x)
            for (std::int64_t y = box.lo[1]; y <= box.hi[1]; ++y)
                for (std::int64_t z = box.lo[2]; z <= box.hi[2]; ++z) store(x, y, z, value);
    });
    return std::make_unique<DenseField>(g, std::move(values));
}

}  // namespace vdbmarch
