#pragma once
/// @file DensityField.h
/// The field concept, and what a frame sees of a density field before it picks the kernel.
///
/// A density field (SparseField over OpenVDB, NanoField over NanoVDB, DenseField, and
/// any new one beside them in a folder of its own) provides, for the kernel, which is a template over it:
///   geometry()                 the map, its inverse, the box M, the voxel size, the support;
///   sampler()                  a per-thread lookup in index space: density(p) at a point,
///                              voxel(i, j, k), corners(i, j, k, v[8]) of a lattice cell
///                              (trilinear() of Trilinear.h over them is density(p)),
///                              uniformDensity(i, j, k) of a cell's brick (UniformBrick.h)
///                              and uniformTable(), whether that is a table lookup;
///   spans(ray, t0, t1, out)    where along an index-space ray density may be > 0, sorted;
///   coarseSpans(...)           a cheaper superset (whole bricks), for shadow rays;
///   bricks(), brickBound()     the 8³ bricks that may hold density (core/Brick.h) and a
///                              bound of their count, for the light cache and the budget.
/// Values are sanitised (model.md §1): inactive voxels 0, none NaN, Inf or negative, so
/// a superset of spans only adds samples of density 0 — and every traversal the same bits.
///
/// The tree-shaped fields derive from DensityField: the frame plans on geometry() and
/// brickBound() (FramePlan.h), then names the concrete type once (frame/KernelDispatch.h).
#include <cstdint>

#include "vdbmarch/engine/field/MediumGeometry.h"

namespace vdbmarch {

class BrickPool;

class DensityField {
public:
    virtual ~DensityField() = default;
    DensityField(const DensityField&) = delete;
    DensityField& operator=(const DensityField&) = delete;

    const MediumGeometry& geometry() const { return mGeometry; }
    /// @brief An upper bound of bricks().size(), without building the list.
    virtual std::uint64_t brickBound() const = 0;
    /// @brief The pool of padded bricks the sampler reads (BrickPool.h), or null where it
    /// reads the tree.
    virtual const BrickPool* brickPool() const = 0;

protected:
    explicit DensityField(const MediumGeometry& geometry) : mGeometry(geometry) {}
    MediumGeometry mGeometry;
};

}  // namespace vdbmarch
