#pragma once
/// @file NanoField.h
/// The medium as a NanoVDB float grid (model.md §11), read in place from its checked and
/// sanitised buffer (inactive = 0, NaN/Inf/negative = 0): the second tree-shaped field
/// beside SparseField, sharing its samplers (BrickPool.h, BrickSampler.h) and its brick map
/// (BrickMap.h). It has no tree walk of its own, so it exists only where its bricks fit a
/// brick map (NanoField::over); a grid past that is read as a SparseField.
/// Includes NanoVDB: keep it out of widely included headers.
#include <cstdint>
#include <memory>
#include <vector>

#include "vdbmarch/engine/field/BrickPool.h"
#include "vdbmarch/engine/field/BrickSampler.h"
#include "vdbmarch/engine/field/DensityField.h"
#include "vdbmarch/engine/field/nanovdb/NanoTree.h"
#include "vdbmarch/engine/majorant/BrickMap.h"

namespace vdbmarch {

class NanoField : public DensityField {
public:
    /// @brief A field over the float grid at the start of `buffer` (checked, its values
    /// sanitised: model.md §1) placed by `geometry`; null where its bricks do not fit a
    /// brick map (more than kMaxMapBricks of BrickCoverage.h, the memory budget, or an index
    /// box brick origins cannot hold).
    static std::unique_ptr<NanoField> over(std::shared_ptr<const std::uint8_t> buffer, const MediumGeometry& geometry);

    const NanoFloatGrid& grid() const { return *reinterpret_cast<const NanoFloatGrid*>(mBuffer.get()); }

    /// @brief The bricks that may hold density (core/Brick.h), sorted and unique.
    std::vector<BrickOrigin> bricks() const { return mBrickMap.origins(); }
    std::uint64_t brickBound() const override { return mBrickBound; }

    /// The tree's side of the shared sampler (BrickSampler.h), through a per-thread accessor.
    class Leaves {
    public:
        explicit Leaves(const NanoFloatGrid& grid) : mAcc(grid.getAccessor()) {}
        const float* leaf(int x, int y, int z) {
            const NanoLeaf* l = mAcc.probeLeaf(nanovdb::Coord(x, y, z));
            return l ? l->data()->mValues : nullptr;
        }
        float value(int x, int y, int z) { return mAcc.getValue(nanovdb::Coord(x, y, z)); }

    private:
        static_assert(NanoLeaf::DIM == kBrickSize, "a leaf is the brick");
        nanovdb::DefaultReadAccessor<float> mAcc;
    };
    /// @brief Per-thread density lookup in index space (not thread-safe; one per thread):
    /// the brick pool's where the field has one, else the tree's.
    using Sampler = PooledSampler<Leaves>;

    Sampler sampler() const { return Sampler(mBrickMap, mPool, Leaves(grid()), mGeometry.interpolation); }

    /// @brief The brick pool (empty past the memory budget).
    const BrickPool& pool() const { return mPool; }
    const BrickPool* brickPool() const override { return mPool.empty() ? nullptr : &mPool; }

    /// @brief Spans of the ray within [t0, t1] that may hold density: each brick's box of cells.
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const {
        if (mBrickMap.empty()) return out.clear();
        mBrickMap.fineSpans(ray, t0, t1, out);
    }
    /// @brief Whole bricks: a cheaper superset, for shadow rays.
    void coarseSpans(const Ray& ray, double t0, double t1, SpanList& out) const {
        if (mBrickMap.empty()) return out.clear();
        mBrickMap.spans(ray, t0, t1, out);
    }

private:
    NanoField(std::shared_ptr<const std::uint8_t> buffer, const MediumGeometry& geometry)
        : DensityField(geometry), mBuffer(std::move(buffer)) {}

    std::shared_ptr<const std::uint8_t> mBuffer;
    BrickMap mBrickMap;  // empty only when no brick may hold density
    BrickPool mPool;
    std::uint64_t mBrickBound = 0;
};

}  // namespace vdbmarch
