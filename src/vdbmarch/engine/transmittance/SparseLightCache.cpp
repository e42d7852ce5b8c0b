#include "vdbmarch/engine/transmittance/SparseLightCache.h"
#include "vdbmarch/engine/transmittance/LightRefinement.h"

#include <tbb/parallel_for.h>

namespace vdbmarch {

namespace {

std::uint64_t hashBrick(const SparseLightCache::Brick& b) {
    std::uint64_t h = std::uint32_t(b[0] >> kBrickShift);
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(b[1] >> kBrickShift);
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(b[2] >> kBrickShift);
    return h ^ (h >> 29);
}

}  // namespace

std::int64_t SparseLightCache::find(const Brick& b) const {
    if (mTable.empty()) return -1;
    const std::size_t mask = mTable.size() - 1;
    for (std::size_t h = hashBrick(b) & mask;; h = (h + 1) & mask) {
        const std::int64_t i = mTable[h];
        if (i < 0 || mBricks[std::size_t(i)] == b) return i;
    }
}

void SparseLightCache::build(std::vector<Brick> bricks, std::size_t lights, const Settings& settings,
                             const EvaluatorFactory& makeEvaluator, const SteepCells& steepCells,
                             const Progress& progress, const NearFieldFactory& makeNearField) {
    mBricks = std::move(bricks);
    mLights = lights;
    mStats = Stats{};
    std::size_t capacity = 16;
    while (capacity < 2 * mBricks.size()) capacity *= 2;
    mTable.assign(capacity, -1);
    for (std::size_t i = 0; i < mBricks.size(); ++i) {
        std::size_t h = hashBrick(mBricks[i]) & (capacity - 1);
        while (mTable[h] >= 0) h = (h + 1) & (capacity - 1);
        mTable[h] = std::int64_t(i);
    }
    mRecords.assign(mBricks.size() * lights, Record{});
    mValues.clear();
    {
        // Per brick in parallel, then concatenated in brick order: the same list for any
        // thread count.
        std::vector<std::vector<Brick>> perBrick(mBricks.size());
        if (steepCells)
            tbb::parallel_for(std::size_t(0), mBricks.size(), [&](std::size_t a) { steepCells(mBricks[a], perBrick[a]); });
        mSteep.clear();
        mSteepStart.assign(mBricks.size() + 1, 0);
        for (std::size_t a = 0; a < mBricks.size(); ++a) {
            mSteepStart[a] = mSteep.size();
            mSteep.insert(mSteep.end(), perBrick[a].begin(), perBrick[a].end());
        }
        mSteepStart[mBricks.size()] = mSteep.size();
    }
    std::uint64_t done = 0, planned = 0;
    for (std::size_t l = 0; l < lights; ++l) {
        LightRefinement refinement(*this, l, settings, makeEvaluator, makeNearField, progress, done, planned);
        refinement.run();
        done = refinement.raysTraced();
    }
    std::vector<Brick>().swap(mSteep);
    std::vector<std::size_t>().swap(mSteepStart);
    mStats.bricks = mBricks.size() * lights;
    mStats.shadowRays = done;
    mStats.bytes = mValues.size() * sizeof(float) + mRecords.size() * sizeof(Record) +
                   mBricks.size() * sizeof(Brick) + mTable.size() * sizeof(std::int64_t);
}

}  // namespace vdbmarch
