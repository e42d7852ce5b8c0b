#pragma once
/// @file SparseField.h
/// The medium as the sanitised OpenVDB tree (inactive = 0, NaN/Inf/negative = 0), looked
/// up in a pool of padded bricks (BrickPool.h) or, where there is none, through a
/// per-thread accessor; traversed hierarchically: a two-level brick map (BrickMap.h) or,
/// for media too large for one, the tree's own HDDA (Hdda.h).
/// Includes OpenVDB: keep it out of widely included headers.
#include <memory>
#include <optional>
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/field/BrickCoverage.h"
#include "vdbmarch/engine/field/BrickPool.h"
#include "vdbmarch/engine/field/BrickSampler.h"
#include "vdbmarch/engine/field/DensityField.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/field/openvdb/BrickCover.h"
#include "vdbmarch/engine/majorant/BrickMap.h"
#include "vdbmarch/engine/majorant/openvdb/Hdda.h"

namespace vdbmarch {

class SparseField : public DensityField {
public:
    SparseField(openvdb::FloatGrid::ConstPtr grid, const MediumGeometry& geometry);

    /// @brief A field of no density over `geometry`: the medium of a fire without smoke
    /// (model.md §8), whose support is the emission's alone, so its spans are the
    /// emission's (the marcher's union) and it scatters and absorbs nothing.
    static std::unique_ptr<SparseField> withoutDensity(const MediumGeometry& geometry) {
        return std::make_unique<SparseField>(openvdb::FloatGrid::create(0.0f), geometry);
    }

    /// @brief Whether spans come from the brick map (else from the tree's HDDA).
    bool usesBrickMap() const { return !mHdda; }

    /// Bricks (BrickCover.h) up to which rays walk a BrickMap instead of the tree.
    static constexpr std::uint64_t kMaxMapBricks = vdbmarch::kMaxMapBricks;

    const openvdb::FloatGrid& grid() const { return *mGrid; }

    /// @brief densityBricks(tree) (BrickCover.h), read off the brick map where there is one
    /// instead of a second pass over every voxel; in the calling task arena otherwise.
    std::vector<BrickOrigin> bricks() const {
        return mBrickMap.empty() ? densityBricks(mGrid->tree()) : mBrickMap.origins();
    }
    /// @brief An upper bound of bricks().size(), without building the list.
    std::uint64_t brickBound() const override { return densityBrickBound(mGrid->tree()); }

    /// The tree's side of the shared sampler (BrickSampler.h), through a per-thread accessor.
    class Leaves {
    public:
        explicit Leaves(const openvdb::FloatTree& tree) : mAcc(tree) {}
        const float* leaf(int x, int y, int z) {
            const LeafT* l = mAcc.probeConstLeaf(openvdb::Coord(x, y, z));
            return l ? l->buffer().data() : nullptr;
        }
        float value(int x, int y, int z) { return mAcc.getValue(openvdb::Coord(x, y, z)); }

    private:
        using LeafT = openvdb::FloatTree::LeafNodeType;
        static_assert(LeafT::DIM == kBrickSize, "a leaf is the brick");
        openvdb::FloatGrid::ConstAccessor mAcc;
    };
    /// @brief Per-thread density lookup in index space (not thread-safe; one per thread):
    /// the brick pool's where the field has one, else the tree's.
    using Sampler = PooledSampler<Leaves>;

    Sampler sampler() const { return Sampler(mBrickMap, mPool, Leaves(mGrid->tree()), mGeometry.interpolation); }

    /// @brief The brick pool (empty without a brick map, or past the memory budget).
    const BrickPool& pool() const { return mPool; }
    const BrickPool* brickPool() const override { return mPool.empty() ? nullptr : &mPool; }

    /// @brief Spans of the ray within [t0, t1] that may hold density: each brick's box of
    /// cells from the brick map, else the tree's hierarchical DDA.
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const {
        if (mHdda) return mHdda->spans(ray, t0, t1, out);
        mBrickMap.fineSpans(ray, t0, t1, out);
    }
    /// @brief Spans that may also cover some empty space, cheaper to find: whole bricks
    /// from the brick map, else Hdda::spans' coarse form.
    void coarseSpans(const Ray& ray, double t0, double t1, SpanList& out) const {
        if (mHdda) return mHdda->spans(ray, t0, t1, out, true);
        mBrickMap.spans(ray, t0, t1, out);
    }

private:
    openvdb::FloatGrid::ConstPtr mGrid;
    std::optional<Hdda> mHdda;
    BrickMap mBrickMap;
    BrickPool mPool;
};

}  // namespace vdbmarch
