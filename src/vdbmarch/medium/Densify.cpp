#include "vdbmarch/medium/Densify.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>

#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/medium/DenseMedium.h"
#include "vdbmarch/medium/SparseMedium.h"

namespace vdbmarch {

namespace {
std::uint64_t physicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : (std::uint64_t(8) << 30);
}

std::string gib(std::uint64_t bytes) { return fmt::format("{:.3f} GiB", double(bytes) / double(1ull << 30)); }
}  // namespace

TraversalChoice chooseTraversal(const MediumGeometry& geometry, Traversal requested) {
    TraversalChoice c;
    const std::uint64_t points = geometry.densePointCount();
    c.denseBytes = points * sizeof(float);
    c.budgetBytes = std::min<std::uint64_t>(std::uint64_t(2) << 30, physicalMemory() / 10);
    c.occupancy = double(geometry.activeVoxels) / double(points);
    const bool fits = c.denseBytes <= c.budgetBytes;
    switch (requested) {
        case Traversal::Hdda:
            c.dense = false;
            c.reason = "hdda (requested)";
            break;
        case Traversal::Dda:
            if (!fits)
                throw inputError(fmt::format("--traversal dda needs a dense copy of {} ({} points), over the budget of {}",
                                             gib(c.denseBytes), points, gib(c.budgetBytes)));
            c.dense = true;
            c.reason = "dda (requested)";
            break;
        case Traversal::Auto:
            c.dense = fits && c.occupancy >= 0.25;
            c.reason = c.dense ? "dda (auto: dense copy fits and occupancy >= 25%)"
                               : (fits ? "hdda (auto: occupancy < 25%)" : "hdda (auto: dense copy over budget)");
            break;
    }
    return c;
}

std::unique_ptr<DenseMedium> densify(const SparseMedium& sparse) {
    const MediumGeometry& g = sparse.geometry();
    std::array<int, 3> lo, dim;
    for (int a = 0; a < 3; ++a) {
        lo[a] = g.activeLo[a] - 1;
        dim[a] = g.activeHi[a] - g.activeLo[a] + 3;
    }
    std::vector<float> values(std::size_t(dim[0]) * dim[1] * dim[2], 0.0f);
    auto store = [&](const openvdb::Coord& c, float v) {
        values[(std::size_t(c.x() - lo[0]) * dim[1] + (c.y() - lo[1])) * dim[2] + (c.z() - lo[2])] = v;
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
        for (int x = box.min().x(); x <= box.max().x(); ++x)
            for (int y = box.min().y(); y <= box.max().y(); ++y)
                for (int z = box.min().z(); z <= box.max().z(); ++z) store(openvdb::Coord(x, y, z), *tiles);
    }
    return std::make_unique<DenseMedium>(g, std::move(values));
}

}  // namespace vdbmarch
