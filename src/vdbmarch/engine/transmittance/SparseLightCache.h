#pragma once
/// @file SparseLightCache.h
/// An option beyond model.md (`--light-cache`): the `exact` shadow optical depth τ_l toward
/// each directional light, computed once on a lattice that follows the density's sparse
/// topology and is coarsened where τ_l is smooth, then interpolated at camera samples.
///
/// The medium is cut into bricks of 8³ lattice cells (a sample x belongs to the brick of
/// ⌊x⌋ & ~7); only bricks whose cells can hold density exist. Per brick and light, τ_l is
/// stored at the corners of cells of edge S = 8, 4, 2 or 1 voxels: the coarsest S whose
/// trilinear interpolation matches exact shadow rays at every point of the next finer
/// lattice (for S = 1: at every cell centre) to within the tolerance on the transmittance.
/// Lattice-point tests cannot see τ_l curve inside one voxel cell, where the density
/// itself changes steeply (a dense medium's edge): the centres of such "steep" cells are
/// tested at every level too. A brick that fails at S = 1 is tested once more with the
/// near field (CellDepth.h): τ_l = the exact depth across the sample's own voxel cell plus
/// the S = 1 lattice interpolated where the ray leaves that cell; the same points, no new
/// rays. A brick that fails that too stores nothing: its samples trace exact shadow rays.
/// Every stored value is an exact shadow ray from that point, so the cache is the same for
/// any thread count and traversal. docs/model.md gives its measured error.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/field/Trilinear.h"

namespace vdbmarch {

class SparseLightCache {
public:
    using Brick = BrickOrigin;

    struct Settings {
        /// Largest accepted |T_interp − T_exact| / max(T_exact, floorT) at a test point,
        /// with T = exp(−σt,max·τ): a relative bound where light arrives, absolute in shadow.
        double tolerance = 1e-2;
        double floorT = 0.05;
        double sigmaTMax = 1;  ///< the largest channel of σt (per unit density)
        /// Bytes the refinement may hold at once; past it, bricks still failing go exact.
        std::uint64_t budgetBytes = ~std::uint64_t(0);
        /// Shadow rays a brick would take per light if left to exact rays (its camera
        /// samples), E; infinite for `on`. Finite (`auto`): a level is tried first on a
        /// pilot of bricks and goes on only if pass rate × E ≥ its rays per brick (with
        /// few bricks: while it costs at most E/2). docs/model.md §light cache.
        double exactRaysPerBrick = std::numeric_limits<double>::infinity();
        /// Per brick (in the build's brick order), E of that brick, overriding the one
        /// figure above where not empty (`auto`: the camera pre-pass, frame/BrickFootprint.h):
        /// a brick is tried at a level only if it would save at least that level's rays.
        std::vector<double> exactRaysOf;
        bool gated() const { return !exactRaysOf.empty() || std::isfinite(exactRaysPerBrick); }
        double exactRays(std::size_t brick) const { return exactRaysOf.empty() ? exactRaysPerBrick : exactRaysOf[brick]; }
    };

    /// @brief New shadow rays per brick a level costs, in an infinite field of bricks: at
    /// S = 8, 4, 2 the points of the next finer lattice not yet traced (7 per cell), at
    /// S = 1 the 512 cell centres.
    static double levelCost(int shift) {
        static constexpr double kCost[4] = {512, 448, 56, 8};
        return kCost[shift];
    }

    /// τ_l at an index-space point toward light l; one per task, called from one thread.
    using Evaluator = std::function<double(const Vec3& point, std::size_t light)>;
    using EvaluatorFactory = std::function<Evaluator()>;
    /// The near field toward light l: τ_l from x to the exit of its lattice cell, and
    /// that exit point (cellDepth()).
    using NearField = std::function<double(const Vec3& x, std::size_t light, Vec3& exit)>;
    using NearFieldFactory = std::function<NearField()>;
    /// Appends the base corners of a brick's steep cells (see above) to the list.
    using SteepCells = std::function<void(const Brick& brick, std::vector<Brick>& cells)>;
    /// Called after each batch of shadow rays with (rays so far, rays planned so far).
    using Progress = std::function<void(std::uint64_t done, std::uint64_t planned)>;

    struct Stats {
        std::uint64_t bricks = 0;            ///< bricks × lights
        std::uint64_t perLevel[5] = {};      ///< of those, at S = 8, 4, 2, 1 and exact
        std::uint64_t nearField = 0;         ///< of those at S = 1, the ones with the near field
        std::uint64_t shadowRays = 0;        ///< exact shadow rays traced to build it
        std::uint64_t bytes = 0;             ///< held after the build
    };

    /// @brief Builds the cache over `bricks` (sorted, unique) for `lights` lights, in the
    /// calling thread's task arena. Without `makeNearField` no brick gets the near field.
    void build(std::vector<Brick> bricks, std::size_t lights, const Settings& settings,
               const EvaluatorFactory& makeEvaluator, const SteepCells& steepCells = {},
               const Progress& progress = {}, const NearFieldFactory& makeNearField = {});

    const Stats& stats() const { return mStats; }

private:
    struct Record;

public:
    /// Per-marcher memory of the last brick looked up (consecutive samples share bricks):
    /// its records, one per light, or none where the cache has no such brick.
    struct Cursor {
        Brick brick{{1, 1, 1}};  // not a multiple of kBrickSize: no brick
        const Record* records = nullptr;
    };

    /// Where depth() takes its value from at a point (lookup()).
    enum class Source { Exact, Value, Cell };

    /// @brief depth()'s work up to its trilinear blend, for batched steps: Exact (the cache
    /// holds nothing here), Value (the depth is `value`: the near field's), Cell (the depth
    /// is trilinear(v, f[0], f[1], f[2])).
    /// `floorX` is ⌊x⌋ (the caller's, found once per sample).
    template <class Near>
    Source lookup(std::size_t l, const Vec3& x, const std::array<int, 3>& floorX, Cursor& cursor, Near&& near,
                  float v[8], double f[3], double& value) const {
        const Brick b = brickOf(floorX[0], floorX[1], floorX[2]);
        if (!sameBrick(b, cursor.brick)) {
            cursor.brick = b;
            const std::int64_t index = find(b);
            cursor.records = index < 0 ? nullptr : &mRecords[std::size_t(index) * mLights];
        }
        if (!cursor.records) return Source::Exact;
        const Record& r = cursor.records[l];
        if (r.shift < 0) return Source::Exact;
        const float* grid = &mValues[r.offset];
        if (r.near) {
            // The exit lies on x's own cell, inside this brick's S = 1 grid.
            Vec3 exit;
            const double local = near(x, l, exit);
            value = local + interpolate(grid, kBrickSize + 1, exit.x - b[0], exit.y - b[1], exit.z - b[2]);
            return Source::Value;
        }
        // Cells of edge S = 2^shift: exact binary scaling (1/S from a table, not a division
        // per sample), n = kBrickSize / S + 1 points per axis.
        static constexpr double kInverse[4] = {1.0, 0.5, 0.25, 0.125};
        const double inv = kInverse[r.shift];
        cellOf(grid, (kBrickSize >> r.shift) + 1, (x.x - b[0]) * inv, (x.y - b[1]) * inv, (x.z - b[2]) * inv, v, f);
        return Source::Cell;
    }

    /// @brief Interpolated τ_l toward light l at index point x, or a negative value where
    /// the cache holds nothing (the caller traces an exact shadow ray). `near(x, l, exit)`
    /// is the near field (a NearField, or any callable of that form), called only in
    /// bricks that need it.
    template <class Near>
    double depth(std::size_t l, const Vec3& x, Cursor& cursor, Near&& near) const {
        float v[8];
        double f[3], value = 0.0;
        const std::array<int, 3> floorX = {floorInt(x.x), floorInt(x.y), floorInt(x.z)};
        switch (lookup(l, x, floorX, cursor, near, v, f, value)) {
        case Source::Exact: return -1.0;
        case Source::Value: return value;
        case Source::Cell: break;
        }
        return trilinear(v, f[0], f[1], f[2]);
    }

    /// @brief Trilinear interpolation in an n³ grid of points (x slowest) at grid
    /// coordinates (lx, ly, lz) ∈ [0, n − 1]³; the build's tests use it too.
    static double interpolate(const float* grid, int n, double lx, double ly, double lz) {
        float v[8];
        double f[3];
        cellOf(grid, n, lx, ly, lz, v, f);
        return trilinear(v, f[0], f[1], f[2]);
    }

    /// @brief interpolate()'s cell: its eight values, in trilinear()'s order, and fractions.
    static void cellOf(const float* grid, int n, double lx, double ly, double lz, float v[8], double f[3]) {
        const int i = std::min(int(lx), n - 2), j = std::min(int(ly), n - 2), k = std::min(int(lz), n - 2);
        const float* d = grid + (std::size_t(i) * n + j) * n + k;
        const std::size_t sy = std::size_t(n), sx = std::size_t(n) * n;
        v[0] = d[0], v[1] = d[1], v[2] = d[sy], v[3] = d[sy + 1];
        v[4] = d[sx], v[5] = d[sx + 1], v[6] = d[sx + sy], v[7] = d[sx + sy + 1];
        f[0] = lx - i, f[1] = ly - j, f[2] = lz - k;
    }

private:
    struct Record {
        std::int32_t shift = -1;  ///< log2 S; −1: exact shadow rays
        bool near = false;        ///< S = 1 with the near field
        std::uint64_t offset = 0;  ///< first value in mValues
    };

    std::int64_t find(const Brick& b) const;
    /// One light's refinement, level by level (LightRefinement.cpp).
    class LightRefinement;

    // Every brick's steep cells (base corners), brick a's from mSteepStart[a].
    std::vector<Brick> mSteep;
    std::vector<std::size_t> mSteepStart;

    std::vector<Brick> mBricks;        // sorted
    std::vector<std::int64_t> mTable;  // open addressing over mBricks, −1 = empty
    std::size_t mLights = 0;
    std::vector<Record> mRecords;      // brick-major, light-minor
    std::vector<float> mValues;
    Stats mStats;
};

}  // namespace vdbmarch
