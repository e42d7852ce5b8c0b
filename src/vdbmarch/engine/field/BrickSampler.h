#pragma once
/// @file BrickSampler.h
/// The density lookup every tree-shaped field shares (SparseField over OpenVDB, NanoField
/// over NanoVDB): values at an index point, a voxel, or a cell's eight corners, read from
/// the 8³ leaf under the point and, for cells on a leaf's upper faces, its neighbours,
/// each found once per leaf entered. `Leaves` is the tree's side of it:
///   const float* leaf(int x, int y, int z);  // the 512 values of the leaf at that brick
///                                            // origin (x slowest), or null if none
///   float value(int x, int y, int z);        // the tile's or background's value there
/// Values must already be sanitised (model.md §1): inactive voxels 0, none NaN or < 0.
#include <algorithm>
#include <climits>
#include <utility>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/Options.h"
#include "vdbmarch/engine/field/Trilinear.h"

namespace vdbmarch {

/// Per-thread (not thread-safe; one per thread).
template <class Leaves>
class BrickSampler {
public:
    BrickSampler(Leaves leaves, Interpolation interp) : mLeaves(std::move(leaves)), mNearest(interp == Interpolation::Nearest) {}

    double density(const Vec3& p) { return densityAt(*this, p, mNearest); }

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
    static constexpr int kBrickValues = kBrickSize * kBrickSize * kBrickSize;
    static_assert(kBrickSize == 8, "the index arithmetic above is for 8³ bricks");

    /// Makes (i, j, k)'s leaf the current one; its neighbours are found again lazily.
    void enter(int i, int j, int k) {
        const int x = brickFloor(i), y = brickFloor(j), z = brickFloor(k);
        if (x == mOrigin[0] && y == mOrigin[1] && z == mOrigin[2]) return;
        mOrigin[0] = x;
        mOrigin[1] = y;
        mOrigin[2] = z;
        mLoaded = 0;
    }

    /// The values of the current leaf (n = 0) or of its neighbour n (+kBrickSize on x if n & 4,
    /// on y if n & 2, on z if n & 1), looked up once per leaf entered: consecutive
    /// cells mostly share a leaf and its upper neighbours (the tree is const). Where
    /// no leaf exists, a brick of the tile's or background's value stands in.
    const float* brick(int n) {
        if (mLoaded & (1u << n)) return mBricks[n];
        const int x = mOrigin[0] + (n >> 2) * kBrickSize, y = mOrigin[1] + ((n >> 1) & 1) * kBrickSize,
                  z = mOrigin[2] + (n & 1) * kBrickSize;
        const float* data = mLeaves.leaf(x, y, z);
        if (!data) data = standIn(n, mLeaves.value(x, y, z));
        mBricks[n] = data;
        mLoaded |= 1u << n;
        return data;
    }

    /// Where no leaf exists: a brick of zeros, or (inside an active tile, whose every
    /// region reads the same value) slot n filled once per value.
    const float* standIn(int n, float value) {
        if (value == 0.0f) return zeroBrick();
        if (mTiles.empty()) {
            mTiles.resize(std::size_t(8 * kBrickValues));
            std::fill(std::begin(mTileValue), std::end(mTileValue), 0.0f);
        }
        float* fill = &mTiles[std::size_t(n * kBrickValues)];
        if (mTileValue[n] != value) {
            std::fill(fill, fill + kBrickValues, value);
            mTileValue[n] = value;
        }
        return fill;
    }

    static const float* zeroBrick() {
        static const std::vector<float> zeros(kBrickValues, 0.0f);
        return zeros.data();
    }

    Leaves mLeaves;
    bool mNearest;
    // The current leaf (an origin no brick has until the first lookup: INT_MAX is odd)
    // and the bricks of it and its neighbours found so far (bit n of mLoaded: mBricks[n]).
    int mOrigin[3] = {INT_MAX, INT_MAX, INT_MAX};
    unsigned mLoaded = 0;
    const float* mBricks[8] = {};
    std::vector<float> mTiles;  // constant stand-ins for active tiles, on demand
    float mTileValue[8] = {};   // the value each stand-in holds (0: none yet)
};

}  // namespace vdbmarch
