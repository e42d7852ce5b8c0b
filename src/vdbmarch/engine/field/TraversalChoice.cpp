#include "vdbmarch/engine/field/TraversalChoice.h"

#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/engine/field/MediumGeometry.h"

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
    // A float per index-space brick too (DenseField's uniform densities): at most one
    // brick more per axis than the copy's own brick grid.
    std::uint64_t uniform = sizeof(float);
    for (const std::int64_t d : dims) uniform = saturatingMul(uniform, ceilDiv(d > 0 ? std::uint64_t(d) : 0, std::uint64_t(kBrickSize)) + 1);
    return saturatingAdd(saturatingAdd(saturatingAdd(saturatingMul(points, sizeof(float)), cells), bricks), uniform);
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
            c.dense = small && c.occupancy >= kDenseOccupancy;
            if (c.dense) {
                c.reason = fmt::format("dda (auto: dense copy fits and occupancy >= {:g}%)", 100 * kDenseOccupancy);
            } else if (small) {
                c.reason = fmt::format("hdda (auto: occupancy < {:g}%)", 100 * kDenseOccupancy);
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

}  // namespace vdbmarch
