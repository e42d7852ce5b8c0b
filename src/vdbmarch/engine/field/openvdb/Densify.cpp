#include "vdbmarch/engine/field/openvdb/Densify.h"

#include <limits>
#include <stdexcept>

#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"

namespace vdbmarch {

std::unique_ptr<DenseField> densify(const SparseField& sparse) {
    const MediumGeometry& g = sparse.geometry();
    const std::array<std::int64_t, 3> lo = g.latticeLo(), dim = g.latticeDims();
    const std::uint64_t points = g.densePointCount();
    if (points == kSaturated || points > std::numeric_limits<std::size_t>::max() / sizeof(float))
        throw std::length_error("dense copy: lattice too large");
    std::vector<float> values(std::size_t(points), 0.0f);
    // 64-bit offsets: a coordinate minus the lattice origin cannot overflow.
    auto store = [&](const openvdb::Coord& c, float v) {
        values[(std::size_t(c.x() - lo[0]) * std::size_t(dim[1]) + std::size_t(c.y() - lo[1])) * std::size_t(dim[2]) +
               std::size_t(c.z() - lo[2])] = v;
    };
    const auto& tree = sparse.grid().tree();
    // Leaves write disjoint voxels, so they fill the array in parallel.
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(tree);
    leaves.foreach([&](const openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
        for (auto it = leaf.cbeginValueOn(); it; ++it) store(it.getCoord(), *it);
    });
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        // 64-bit loop counters: a tile ending at INT_MAX must not overflow `++x`.
        for (std::int64_t x = box.min().x(); x <= box.max().x(); ++x)
            for (std::int64_t y = box.min().y(); y <= box.max().y(); ++y)
                for (std::int64_t z = box.min().z(); z <= box.max().z(); ++z)
                    store(openvdb::Coord(int(x), int(y), int(z)), *tiles);
    }
    return std::make_unique<DenseField>(g, std::move(values));
}

}  // namespace vdbmarch
