#include "vdbmarch/pipeline/io/openvdb/GridFields.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/GridCopy.h"

namespace vdbmarch {

using openvdb::FloatGrid;

Affine affineOf(const openvdb::math::Transform& xf) {
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    Affine a;
    // OpenVDB multiplies row vectors (p' = p·M); Affine multiplies column vectors.
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.m[r][c] = m(c, r);
    a.t = Vec3(m(3, 0), m(3, 1), m(3, 2));
    return a;
}


/// Refuses a medium whose world box is not finite, or lies so far from the origin
/// relative to its size that world positions along a ray lose all precision.
void checkPlacement(const std::string& path, const std::string& label, const MediumGeometry& g) {
    Vec3 lo, hi;
    g.worldBounds(lo, hi);
    double far = 0, extent = 0;
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]))
            throw inputError(fmt::format("{}: grid '{}' has a transform that places it at non-finite world positions",
                                         path, label));
        far = std::max({far, std::abs(lo[i]), std::abs(hi[i])});
        extent = std::max(extent, hi[i] - lo[i]);
    }
    if (!(extent > 0) || far > 1e12 * extent)
        throw inputError(fmt::format("{}: grid '{}' is {:g} across but {:g} from the origin: world positions would lose "
                                     "their precision (corrupt transform?)", path, label, extent, far));
}

MediumGeometry placedGeometry(const std::string& path, const std::string& label, const Affine& indexToWorld,
                              const std::array<int, 3>& activeLo, const std::array<int, 3>& activeHi,
                              std::uint64_t activeVoxels, Interpolation interp) {
    MediumGeometry geom;
    geom.indexToWorld = indexToWorld;
    if (!(std::abs(geom.indexToWorld.determinant()) > 0))
        throw inputError(fmt::format("{}: grid '{}' has a singular transform", path, label));
    geom.worldToIndex = geom.indexToWorld.inverse();
    geom.voxelSize = std::min({length(geom.indexToWorld.column(0)), length(geom.indexToWorld.column(1)),
                               length(geom.indexToWorld.column(2))});
    geom.activeLo = activeLo;
    geom.activeHi = activeHi;
    geom.activeVoxels = activeVoxels;
    geom.setSupport(interp);
    checkPlacement(path, label, geom);
    return geom;
}

/// The medium's geometry (model.md §1) from the grid's transform and active voxels.
MediumGeometry geometryOf(const std::string& path, const std::string& label, const FloatGrid& grid,
                          Interpolation interp) {
    const openvdb::CoordBBox bbox = grid.evalActiveVoxelBoundingBox();
    std::array<int, 3> lo, hi;
    for (int i = 0; i < 3; ++i) {
        lo[i] = bbox.min()[i];
        hi[i] = bbox.max()[i];
    }
    return placedGeometry(path, label, affineOf(grid.transform()), lo, hi, grid.activeVoxelCount(), interp);
}

/// A scalar grid of §8 read as a field: sanitised as the density is, over its own
/// transform; null when empty (a warning says so, naming its role).
std::shared_ptr<const SparseField> scalarField(const std::string& path, const GridEntry& entry, const char* role,
                                               const openvdb::GridBase::Ptr& base, Interpolation interp,
                                               LoadReport& report, double& max) {
    Counts counts;
    FloatGrid::Ptr grid;
    if (auto f = openvdb::gridPtrCast<FloatGrid>(base)) grid = sanitisedCopy(*f, counts);
    else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) grid = sanitisedCopy(*d, counts);
    else
        throw inputError(fmt::format("{}: {} '{}' has an unsupported tree layout ({})", path, role,
                                     entry.label(), base->type()));
    if (counts.inconsistent)
        throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' has an inconsistent tree", path, entry.label()));
    if (counts.nonFinite > 0)
        report.warnings.push_back(fmt::format("grid '{}': {} NaN/Inf values read as 0", entry.label(), counts.nonFinite));
    report.memoryBytes += grid->memUsage();
    max = counts.max;
    if (grid->activeVoxelCount() == 0) {
        report.warnings.push_back(fmt::format("{} '{}' is empty (no active voxels or tiles): it adds nothing",
                                              role, entry.label()));
        return nullptr;
    }
    if (!counts.positive)
        report.warnings.push_back(fmt::format("{} '{}' holds no value above 0: it adds nothing", role,
                                              entry.label()));
    return std::make_shared<SparseField>(grid, geometryOf(path, entry.label(), *grid, interp));
}

/// Channel `c` of a colour grid (model.md §8): a vec3 grid's component, or a scalar
/// grid, NaN/±Inf → 0 and clamped to [0, 1], its background likewise.
ColorChannel colorChannel(const std::string& path, const GridEntry& entry, const openvdb::GridBase::Ptr& base, int c,
                          Interpolation interp, LoadReport& report, std::uint64_t& nonFinite) {
    Counts counts;
    FloatGrid::Ptr grid;
    double background = 0;
    auto scalar = [&](double v, std::uint64_t& nf, std::uint64_t&) { return clampedColor(v, nf); };
    auto component = [&](const auto& v, std::uint64_t& nf, std::uint64_t&) { return clampedColor(double(v[c]), nf); };
    if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base)) {
        grid = mappedCopy(*v, counts, component);
        background = v->background()[c];
    } else if (auto w = openvdb::gridPtrCast<openvdb::Vec3DGrid>(base)) {
        grid = mappedCopy(*w, counts, component);
        background = w->background()[c];
    } else if (auto f = openvdb::gridPtrCast<FloatGrid>(base)) {
        grid = mappedCopy(*f, counts, scalar);
        background = f->background();
    } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
        grid = mappedCopy(*d, counts, scalar);
        background = d->background();
    } else {
        throw inputError(fmt::format("{}: colour grid '{}' has an unsupported tree layout ({})", path, entry.label(),
                                     base->type()));
    }
    if (counts.inconsistent)
        throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' has an inconsistent tree", path, entry.label()));
    nonFinite += counts.nonFinite;
    report.memoryBytes += grid->memUsage();
    std::uint64_t unused = 0;
    const float bg = clampedColor(background, unused);
    const Affine indexToWorld = affineOf(grid->transform());
    if (!(std::abs(indexToWorld.determinant()) > 0))
        throw inputError(fmt::format("{}: grid '{}' has a singular transform", path, entry.label()));
    return ColorChannel(grid, indexToWorld.inverse(), bg, interp);
}

}  // namespace vdbmarch
