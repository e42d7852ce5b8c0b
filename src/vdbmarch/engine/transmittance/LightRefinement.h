#pragma once
/// @file LightRefinement.h
/// One light's part of SparseLightCache::build (private to the cache): levels S = 8, 4,
/// 2, 1 over the bricks still failing, each tracing the exact τ it lacks, interpolating
/// each brick's grid and testing it (SparseLightCache.h says against what); under `auto`
/// a level is first tried on a pilot of bricks and goes on only where it pays.
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "vdbmarch/engine/transmittance/SparseLightCache.h"

namespace vdbmarch {

class SparseLightCache::LightRefinement {
public:
    /// `done` and `planned` are the build's running totals of shadow rays (for progress).
    LightRefinement(SparseLightCache& cache, std::size_t light, const Settings& settings,
                    const EvaluatorFactory& makeEvaluator, const NearFieldFactory& makeNearField,
                    const Progress& progress, std::uint64_t done, std::uint64_t& planned);

    /// @brief Refines every brick for this light, storing the grids that pass.
    void run();
    /// Shadow rays traced so far by the build, this light's included.
    std::uint64_t raysTraced() const { return mDone.load(); }

private:
    using Point = std::array<int, 3>;  // an integer lattice point, index space

    /// Exact τ at lattice points found so far, sorted by point: every level and test of a
    /// brick reads its neighbours' points instead of tracing them again.
    struct Known {
        std::vector<Point> points;
        std::vector<float> values;
        float at(const Point& p) const;  ///< p must be known
        std::uint64_t bytes() const { return points.size() * (sizeof(Point) + sizeof(float)); }
    };

    /// The outcome of one brick's tests at a level.
    struct Verdict {
        bool pass = false, near = false;
        std::uint64_t rays = 0;  ///< exact shadow rays the tests traced
    };

    /// Level `shift` over the bricks `set` (indices into the cache's bricks, sorted):
    /// traces what it lacks, stores the bricks that pass and returns those that fail in
    /// `failing`. False: over the memory budget, nothing done.
    bool level(int shift, const std::vector<std::uint32_t>& set, std::vector<std::uint32_t>& failing);
    /// The level's points and its tests' (the next finer lattice) not yet known.
    std::vector<Point> missingPoints(int shift, const std::vector<std::uint32_t>& set) const;
    /// Traces `todo` in parallel and merges it into the known points.
    void trace(const std::vector<Point>& todo);
    /// S > 1: the next finer lattice's points and the brick's steep cells' centres.
    Verdict testCoarse(int shift, std::uint32_t brick, const float* grid, Evaluator& eval);
    /// S = 1: every cell centre, by the lattice alone and with the near field.
    Verdict testFinest(std::uint32_t brick, const float* grid, Evaluator& eval);
    /// Whether an interpolated τ is within the tolerance of the exact one.
    bool accepted(double interp, double exact) const;

    /// Runs `eval(i, evaluator)` for i in [0, count) in parallel, one evaluator per task;
    /// each returns the rays it traced, added to the total and reported after each range.
    template <class F>
    void forEachParallel(std::size_t count, F&& eval);

    SparseLightCache& mCache;
    std::size_t mLight;
    const Settings& mSettings;
    const EvaluatorFactory& mMakeEvaluator;
    const NearFieldFactory& mMakeNearField;
    const Progress& mProgress;
    std::atomic<std::uint64_t> mDone;
    std::uint64_t& mPlanned;
    Known mKnown;
    // Exact τ at a brick's steep cells' centres, traced the first time the brick passes
    // its lattice tests (most failing bricks never need them) and kept for finer levels.
    std::vector<float> mSteepTau;
    std::vector<std::uint8_t> mSteepTraced;
};

}  // namespace vdbmarch
