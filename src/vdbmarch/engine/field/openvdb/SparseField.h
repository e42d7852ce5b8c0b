#pragma once
/// @file SparseField.h
/// The medium as the sanitised OpenVDB tree (inactive = 0, NaN/Inf/negative = 0), looked
/// up through a per-thread accessor, traversed hierarchically: a two-level brick map
/// (BrickMap.h) or, for media too large for one, the tree's own HDDA (Hdda.h).
/// Includes OpenVDB: keep it out of widely included headers.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/field/openvdb/BrickCover.h"
#include "vdbmarch/engine/majorant/BrickMap.h"
#include "vdbmarch/engine/majorant/openvdb/Hdda.h"

namespace vdbmarch {

class SparseField {
public:
    SparseField(openvdb::FloatGrid::ConstPtr grid, const MediumGeometry& geometry);

    /// @brief Whether spans come from the brick map (else from the tree's HDDA).
    bool usesBrickMap() const { return !mHdda; }

    /// Bricks (BrickCover.h) up to which rays walk a BrickMap instead of the tree.
    static constexpr std::uint64_t kMaxMapBricks = std::uint64_t(1) << 24;

    const MediumGeometry& geometry() const { return mGeometry; }
    const openvdb::FloatGrid& grid() const { return *mGrid; }

    /// @brief densityBricks(tree) (BrickCover.h), read off the brick map where there is one
    /// instead of a second pass over every voxel; in the calling task arena otherwise.
    std::vector<BrickOrigin> bricks() const {
        return mBrickMap.empty() ? densityBricks(mGrid->tree()) : mBrickMap.origins();
    }
    /// @brief An upper bound of bricks().size(), without building the list.
    std::uint64_t brickBound() const { return densityBrickBound(mGrid->tree()); }

    /// @brief Per-thread density lookup in index space (not thread-safe; one per thread).
    class Sampler {
    public:
        Sampler(const openvdb::FloatTree& tree, Interpolation interp) : mAcc(tree), mNearest(interp == Interpolation::Nearest) {}

        double density(const Vec3& p) {
            if (mNearest) return voxel(floorInt(p.x + 0.5), floorInt(p.y + 0.5), floorInt(p.z + 0.5));
            const int bx = floorInt(p.x), by = floorInt(p.y), bz = floorInt(p.z);
            float v[8];
            corners(bx, by, bz, v);
            return trilinear(v, p.x - bx, p.y - by, p.z - bz);
        }

        /// @brief The stored (sanitised) value of voxel (i, j, k); 0 where inactive.
        float voxel(int i, int j, int k) {
            enter(i, j, k);
            return brick(0)[((i & 7) << 6) | ((j & 7) << 3) | (k & 7)];
        }

        /// @brief The eight lattice values of cell [i, i+1]×[j, j+1]×[k, k+1], in the
        /// corner order of trilinear().
        void corners(int i, int j, int k, float v[8]) {
            enter(i, j, k);
            const int li = i & 7, lj = j & 7, lk = k & 7;
            if (li != 7 && lj != 7 && lk != 7) {
                const float* d = brick(0);
                const int n = (li << 6) | (lj << 3) | lk;
                v[0] = d[n];      v[1] = d[n + 1];
                v[2] = d[n + 8];  v[3] = d[n + 9];
                v[4] = d[n + 64]; v[5] = d[n + 65];
                v[6] = d[n + 72]; v[7] = d[n + 73];
                return;
            }
            // A cell on the leaf's upper faces: its corners at +1 on a face axis lie in
            // the neighbour brick n = 4·(x steps) + 2·(y steps) + (z steps), at index 0.
            const int up = (li == 7 ? 4 : 0) | (lj == 7 ? 2 : 0) | (lk == 7 ? 1 : 0);
            const float* b[8];
            for (int n = 0; n < 8; ++n) b[n] = (n & ~up) == 0 ? brick(n) : nullptr;
            const int x0 = li << 6, x1 = ((li + 1) & 7) << 6, nx = up & 4;
            const int y0 = lj << 3, y1 = ((lj + 1) & 7) << 3, ny = up & 2;
            const int z0 = lk, z1 = (lk + 1) & 7, nz = up & 1;
            v[0] = b[0][x0 | y0 | z0];
            v[1] = b[nz][x0 | y0 | z1];
            v[2] = b[ny][x0 | y1 | z0];
            v[3] = b[ny | nz][x0 | y1 | z1];
            v[4] = b[nx][x1 | y0 | z0];
            v[5] = b[nx | nz][x1 | y0 | z1];
            v[6] = b[nx | ny][x1 | y1 | z0];
            v[7] = b[nx | ny | nz][x1 | y1 | z1];
        }

    private:
        using LeafT = openvdb::FloatTree::LeafNodeType;
        static_assert(LeafT::DIM == kBrickSize, "a leaf is the brick");
        static constexpr int kBrickValues = int(LeafT::SIZE);

        /// Makes (i, j, k)'s leaf the current one; its neighbours are found again lazily.
        void enter(int i, int j, int k) {
            const openvdb::Coord origin(brickFloor(i), brickFloor(j), brickFloor(k));
            if (origin == mOrigin) return;
            mOrigin = origin;
            mLoaded = 0;
        }

        /// The values of the current leaf (n = 0) or of its neighbour n (+kBrickSize on x if n & 4,
        /// on y if n & 2, on z if n & 1), looked up once per leaf entered: consecutive
        /// cells mostly share a leaf and its upper neighbours (the tree is const). Where
        /// no leaf exists, a brick of the tile's or background's value stands in.
        const float* brick(int n) {
            if (mLoaded & (1u << n)) return mBricks[n];
            const openvdb::Coord q = mOrigin.offsetBy((n >> 2) * kBrickSize, ((n >> 1) & 1) * kBrickSize, (n & 1) * kBrickSize);
            const float* data = nullptr;
            if (const LeafT* leaf = mAcc.probeConstLeaf(q)) {
                data = leaf->buffer().data();
            } else if (const float value = mAcc.getValue(q); value == 0.0f) {
                data = zeroBrick();
            } else {
                // Inside a tile every region reads the same value: fill a slot once per value.
                if (mTiles.empty()) {
                    mTiles.resize(std::size_t(8 * kBrickValues));
                    std::fill(std::begin(mTileValue), std::end(mTileValue), 0.0f);
                }
                float* fill = &mTiles[std::size_t(n * kBrickValues)];
                if (mTileValue[n] != value) {
                    std::fill(fill, fill + kBrickValues, value);
                    mTileValue[n] = value;
                }
                data = fill;
            }
            mBricks[n] = data;
            mLoaded |= 1u << n;
            return data;
        }

        static const float* zeroBrick() {
            static const std::vector<float> zeros(kBrickValues, 0.0f);
            return zeros.data();
        }

        openvdb::FloatGrid::ConstAccessor mAcc;
        bool mNearest;
        // The current leaf (an origin no leaf has until the first lookup) and the bricks
        // of it and its neighbours found so far (bit n of mLoaded: mBricks[n] is valid).
        openvdb::Coord mOrigin{openvdb::Coord::max()};
        unsigned mLoaded = 0;
        const float* mBricks[8] = {};
        std::vector<float> mTiles;  // constant stand-ins for active tiles, on demand
        float mTileValue[8] = {};   // the value each stand-in holds (0: none yet)
    };

    Sampler sampler() const { return Sampler(mGrid->tree(), mGeometry.interpolation); }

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
    MediumGeometry mGeometry;
    std::optional<Hdda> mHdda;
    BrickMap mBrickMap;
};

}  // namespace vdbmarch
