#pragma once
/// @file BrickPool.h
/// The tree-shaped fields' fast sampler: each occupied brick of the field's brick map
/// copied once into a flat pool of padded bricks, the 9³ lattice points of its 8³ cells
/// (its own voxels and the first planes of its upper neighbours), so that a cell's eight
/// corners are eight loads at fixed strides from one brick, found from the map's bit and
/// rank, never through the tree. A brick whose 9³ values are all one value (inside a
/// tile, a fog's flat interior) shares one stored brick per value: the pool grows with
/// the bricks that hold detail. Its values are read through the tree's own sampler
/// (BrickSampler.h), so every density is the same bits as the tree's. Beside the values
/// it keeps each slot's uniform density (UniformBrick.h), also where the values do not
/// fit the budget: a float per occupied brick.
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/Options.h"
#include "vdbmarch/engine/field/BrickSampler.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/field/UniformBrick.h"
#include "vdbmarch/engine/majorant/BrickMap.h"

namespace vdbmarch {

class BrickPool {
public:
    static constexpr int kSide = kBrickSize + 1;  ///< lattice points per axis of a padded brick
    static constexpr int kValues = kSide * kSide * kSide;

    BrickPool() = default;

    /// @brief Over the occupied bricks of `map`, their values read through a sampler of
    /// `makeSampler()` (one per task; it provides corners(i, j, k, v)), in parallel in the
    /// calling task arena. Empty (no values) when they would not fit `budgetBytes` beside
    /// the map; the uniform densities are kept where they alone fit.
    template <class MakeSampler>
    static BrickPool over(const BrickMap& map, MakeSampler&& makeSampler, std::uint64_t budgetBytes);

    bool empty() const { return mStored.empty(); }
    /// Bytes held: the stored bricks, a slot index and a uniform density per occupied brick.
    std::uint64_t bytes() const {
        return (mValues.size() + mUniform.size()) * sizeof(float) + mStored.size() * sizeof(std::uint32_t);
    }
    /// Whether uniformDensity() answers (false only when not even a float per brick fit).
    bool hasUniformDensities() const { return !mUniform.empty(); }
    /// @brief The one value of every lattice point of the brick in map slot `slot` where
    /// they are all one positive value, else 0 (also for −1: no occupied brick).
    float uniformDensity(std::int64_t slot) const { return slot < 0 ? 0.0f : mUniform[std::size_t(slot)]; }
    /// Occupied bricks (the map's slots) the pool answers for.
    std::uint64_t slots() const { return mStored.size(); }
    /// Bricks stored (one per distinct constant value, one per brick with detail).
    std::uint64_t storedBricks() const { return mValues.size() / kValues; }

    /// @brief The 9³ values of the brick in map slot `slot` (x slowest, z fastest); zeros
    /// for −1 (no occupied brick there).
    const float* brick(std::int64_t slot) const {
        return slot < 0 ? zeros() : &mValues[std::size_t(mStored[std::size_t(slot)]) * kValues];
    }

private:
    /// Brick `o`'s 9³ lattice values into `out`, read as the eight corners of each of its
    /// cells (so a tree sampler finds each neighbour leaf once).
    template <class SamplerT>
    static void readBrick(SamplerT& sampler, const BrickOrigin& o, float* out);
    static const float* zeros() {
        alignas(64) static const float kZeros[kValues] = {};
        return kZeros;
    }
    /// Calls work(begin, end) over [0, count) in parallel ranges (BrickPool.cpp: TBB).
    static void parallelRanges(std::size_t count, const std::function<void(std::size_t, std::size_t)>& work);
    /// From each slot's uniform value (or none: detail), the stored index of each slot and
    /// how many bricks are stored; false when over `maxBytes`.
    bool assign(const std::vector<std::pair<bool, float>>& uniform, std::uint64_t maxBytes);

    std::vector<std::uint32_t> mStored;  // per map slot: its brick in mValues
    std::vector<float> mValues;          // the stored bricks, kValues each
    std::vector<float> mUniform;         // per map slot: uniformDensity()
};

/// Per-thread lookup over a pool (not thread-safe; one per thread): the DensityField
/// sampler's interface (DensityField.h), the same values as BrickSampler.
class PoolSampler {
public:
    PoolSampler(const BrickMap& map, const BrickPool& pool, Interpolation interp)
        : mMap(&map), mPool(&pool), mNearest(interp == Interpolation::Nearest) {}

    double density(const Vec3& p) { return densityAt(*this, p, mNearest); }

    float voxel(int i, int j, int k) { return brickAt(i, j, k)[offset(i, j, k)]; }

    /// The uniform density of the brick holding cell (i, j, k) (UniformBrick.h); needs
    /// the pool's table, not its values.
    float uniformDensity(int i, int j, int k) {
        enter(brickOf(i, j, k));
        return mUniform;
    }

    [[gnu::always_inline]] void corners(int i, int j, int k, float v[8]) {
        constexpr int sy = BrickPool::kSide, sx = sy * sy;
        const float* d = brickAt(i, j, k) + offset(i, j, k);
        v[0] = d[0];      v[1] = d[1];
        v[2] = d[sy];     v[3] = d[sy + 1];
        v[4] = d[sx];     v[5] = d[sx + 1];
        v[6] = d[sx + sy]; v[7] = d[sx + sy + 1];
    }

private:
    static int offset(int i, int j, int k) {
        constexpr int m = kBrickSize - 1;
        return ((i & m) * BrickPool::kSide + (j & m)) * BrickPool::kSide + (k & m);
    }
    const float* brickAt(int i, int j, int k) {
        enter(brickOf(i, j, k));
        return mBrick;
    }
    /// The brick's map slot, found once per brick entered for both its values and its
    /// uniform density (a camera sample asks for both); each only where the pool has it.
    void enter(const BrickOrigin& o) {
        if (sameBrick(o, mOrigin)) return;
        mOrigin = o;
        const std::int64_t slot = mMap->slot(o);
        mBrick = mPool->empty() ? nullptr : mPool->brick(slot);
        mUniform = mPool->hasUniformDensities() ? mPool->uniformDensity(slot) : 0.0f;
    }

    const BrickMap* mMap;
    const BrickPool* mPool;
    bool mNearest;
    BrickOrigin mOrigin{{1, 1, 1}};  // not a multiple of kBrickSize: no brick yet
    const float* mBrick = nullptr;
    float mUniform = 0.0f;
};

/// A tree-shaped field's sampler: the pool's where the field has one (the branch is the
/// same for the whole frame), else the tree's own through `Leaves` (BrickSampler.h).
template <class Leaves>
class PooledSampler {
public:
    PooledSampler(const BrickMap& map, const BrickPool& pool, Leaves leaves, Interpolation interp)
        : mPooled(!pool.empty()), mTable(pool.hasUniformDensities()), mPool(map, pool, interp),
          mTree(std::move(leaves), interp) {}

    double density(const Vec3& p) { return mPooled ? mPool.density(p) : treeDensity(p); }
    float voxel(int i, int j, int k) { return mPooled ? mPool.voxel(i, j, k) : treeVoxel(i, j, k); }
    [[gnu::always_inline]] void corners(int i, int j, int k, float v[8]) {
        if (mPooled) mPool.corners(i, j, k, v);
        else treeCorners(i, j, k, v);
    }
    /// The uniform density of the brick holding cell (i, j, k): the pool's table, or
    /// without one the brick read from the tree (the same answer, more slowly).
    float uniformDensity(int i, int j, int k) { return mTable ? mPool.uniformDensity(i, j, k) : treeUniform(i, j, k); }
    /// Whether uniformDensity() is a table lookup (else it reads the brick).
    bool uniformTable() const { return mTable; }

private:
    // The tree's path, taken only without a pool, stays a call: inlined beside the pool's
    // it crowded the cell walks' hot loops.
    [[gnu::noinline]] double treeDensity(const Vec3& p) { return mTree.density(p); }
    [[gnu::noinline]] float treeVoxel(int i, int j, int k) { return mTree.voxel(i, j, k); }
    [[gnu::noinline]] void treeCorners(int i, int j, int k, float v[8]) { mTree.corners(i, j, k, v); }
    [[gnu::noinline]] float treeUniform(int i, int j, int k) { return readUniformDensity(mTree, brickOf(i, j, k)); }

    bool mPooled, mTable;
    PoolSampler mPool;
    BrickSampler<Leaves> mTree;
};

template <class SamplerT>
void BrickPool::readBrick(SamplerT& sampler, const BrickOrigin& o, float* out) {
    float v[8];
    for (int i = 0; i < kBrickSize; ++i)
        for (int j = 0; j < kBrickSize; ++j)
            for (int k = 0; k < kBrickSize; ++k) {
                sampler.corners(o[0] + i, o[1] + j, o[2] + k, v);
                for (int c = 0; c < 8; ++c)
                    out[((i + ((c >> 2) & 1)) * kSide + j + ((c >> 1) & 1)) * kSide + k + (c & 1)] = v[c];
            }
}

template <class MakeSampler>
BrickPool BrickPool::over(const BrickMap& map, MakeSampler&& makeSampler, std::uint64_t budgetBytes) {
    BrickPool pool;
    if (map.empty() || map.bytes() >= budgetBytes) return pool;
    const std::uint64_t maxBytes = budgetBytes - map.bytes();
    const std::vector<BrickOrigin> origins = map.origins();
    std::vector<std::pair<bool, float>> uniform(origins.size());
    parallelRanges(origins.size(), [&](std::size_t begin, std::size_t end) {
        auto sampler = makeSampler();
        for (std::size_t s = begin; s != end; ++s)
            uniform[s].first = latticeUniform(sampler, origins[s], uniform[s].second);
    });
    const std::uint64_t tableBytes = std::uint64_t(origins.size()) * sizeof(float);
    if (tableBytes > maxBytes) return pool;
    pool.mUniform.resize(origins.size());
    for (std::size_t s = 0; s < origins.size(); ++s)
        pool.mUniform[s] = uniformDensityOf(uniform[s].first, uniform[s].second);
    if (!pool.assign(uniform, maxBytes - tableBytes)) return pool;  // the table alone
    parallelRanges(origins.size(), [&](std::size_t begin, std::size_t end) {
        auto sampler = makeSampler();
        for (std::size_t s = begin; s != end; ++s)
            if (!uniform[s].first) readBrick(sampler, origins[s], &pool.mValues[std::size_t(pool.mStored[s]) * kValues]);
    });
    return pool;
}

}  // namespace vdbmarch
