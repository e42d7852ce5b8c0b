#include "vdbmarch/engine/field/openvdb/Densify.h"

#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/engine/field/dense/DenseLattice.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"

namespace vdbmarch {

std::unique_ptr<DenseField> densify(const SparseField& sparse) {
    DenseLattice lattice(sparse.geometry());
    const auto& tree = sparse.grid().tree();
    // Leaves write disjoint voxels, so they fill the array in parallel.
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(tree);
    leaves.foreach([&](const openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
        for (auto it = leaf.cbeginValueOn(); it; ++it) {
            const openvdb::Coord c = it.getCoord();
            lattice.store(c.x(), c.y(), c.z(), *it);
        }
    });
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        // 64-bit loop counters: a tile ending at INT_MAX must not overflow `++x`.
        for (std::int64_t x = box.min().x(); x <= box.max().x(); ++x)
            for (std::int64_t y = box.min().y(); y <= box.max().y(); ++y)
                for (std::int64_t z = box.min().z(); z <= box.max().z(); ++z) lattice.store(x, y, z, *tiles);
    }
    return std::move(lattice).field();
}

}  // namespace vdbmarch
