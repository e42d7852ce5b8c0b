#include "vdbmarch/engine/field/openvdb/Densify.h"

#include "vdbmarch/engine/EngineError.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"

namespace vdbmarch {

namespace {
std::uint64_t physicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : (std::uint64_t(8) << 30);
}

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return a / b + (a % b != 0); }
}  // namespace

std::uint64_t denseCopyBytes(const MediumGeometry& geometry) {
    const auto dims = geometry.latticeDims();
    const bool nearest = geometry.interpolation == Interpolation::Nearest;
    std::uint64_t points = 1, cells = 1, bricks = 1;
    for (const std::int64_t d : dims) {
        const std::uint64_t p = d > 0 ? std::uint64_t(d) : 0, c = nearest || p == 0 ? p : p - 1;
        points = saturatingMul(points, p);
        cells = saturatingMul(cells, c);
        bricks = saturatingMul(bricks, ceilDiv(c, std::uint64_t(kBrickSize)));
    }
    return saturatingAdd(saturatingAdd(saturatingMul(points, sizeof(float)), cells), bricks);
}

TraversalChoice chooseTraversal(const MediumGeometry& geometry, Traversal requested, std::uint64_t otherBytes) {
    TraversalChoice c;
    const std::uint64_t points = geometry.densePointCount();
    c.denseBytes = denseCopyBytes(geometry);
    c.budgetBytes = memoryBudgetBytes();
    c.autoLimitBytes = std::min<std::uint64_t>(std::uint64_t(2) << 30, physicalMemory() / 10);
    // A saturated point count gives occupancy ≈ 0, never inf or NaN.
    c.occupancy = double(geometry.activeVoxels) / double(std::max<std::uint64_t>(points, 1));
    const std::uint64_t total = saturatingAdd(c.denseBytes, otherBytes);
    const bool fits = total <= c.budgetBytes;
    switch (requested) {
        case Traversal::Hdda:
            c.dense = false;
            c.reason = "hdda (requested)";
            break;
        case Traversal::Dda:
            if (!fits) {
                const auto d = geometry.latticeDims();
                throw EngineError(ErrorKind::Usage, EngineProblem::DenseCopyOverBudget, overBudgetMessage(
                    fmt::format("a dense copy of {}x{}x{} lattice points{}", d[0], d[1], d[2],
                                otherBytes > 0 ? fmt::format(" beside the light cache's {}", describeBytes(otherBytes))
                                               : std::string()),
                    total));
            }
            c.dense = true;
            c.reason = "dda (requested)";
            break;
        case Traversal::Auto: {
            const bool small = fits && c.denseBytes <= c.autoLimitBytes;
            c.dense = small && c.occupancy >= 0.25;
            if (c.dense) {
                c.reason = "dda (auto: dense copy fits and occupancy >= 25%)";
            } else if (small) {
                c.reason = "hdda (auto: occupancy < 25%)";
            } else if (!fits) {
                c.reason = "hdda (auto: dense copy over budget)";
            } else {
                // auto's own limit, not the printed budget, refused it: say which.
                c.reason = fmt::format("hdda (auto: dense copy over auto's limit of {}, min(2 GiB, 10% of RAM))",
                                       describeBytes(c.autoLimitBytes));
            }
            break;
        }
    }
    return c;
}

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
