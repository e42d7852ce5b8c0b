#pragma once
/// @file SparseMedium.h
/// The medium as the sanitised OpenVDB tree (inactive = 0, NaN/Inf/negative = 0), looked
/// up through a per-thread accessor, with the hierarchical DDA as its traversal.
/// Includes OpenVDB: keep it out of widely included headers.
#include <cmath>
#include <memory>

#include <openvdb/openvdb.h>

#include "vdbmarch/medium/MediumGeometry.h"
#include "vdbmarch/medium/Trilinear.h"
#include "vdbmarch/traverse/Hdda.h"

namespace vdbmarch {

class SparseMedium {
public:
    SparseMedium(openvdb::FloatGrid::ConstPtr grid, const MediumGeometry& geometry)
        : mGrid(std::move(grid)), mGeometry(geometry), mHdda(mGrid->tree()) {}

    const MediumGeometry& geometry() const { return mGeometry; }
    const openvdb::FloatGrid& grid() const { return *mGrid; }

    /// @brief Per-thread density lookup in index space (not thread-safe; one per thread).
    class Sampler {
    public:
        Sampler(const openvdb::FloatTree& tree, Interpolation interp) : mAcc(tree), mNearest(interp == Interpolation::Nearest) {}

        double density(const Vec3& p) {
            if (mNearest) return voxel(int(std::floor(p.x + 0.5)), int(std::floor(p.y + 0.5)), int(std::floor(p.z + 0.5)));
            const double bx = std::floor(p.x), by = std::floor(p.y), bz = std::floor(p.z);
            float v[8];
            corners(static_cast<int>(bx), static_cast<int>(by), static_cast<int>(bz), v);
            return trilinear(v, p.x - bx, p.y - by, p.z - bz);
        }

        /// @brief The stored (sanitised) value of voxel (i, j, k); 0 where inactive.
        float voxel(int i, int j, int k) { return mAcc.getValue(openvdb::Coord(i, j, k)); }

        /// @brief The eight lattice values of cell [i, i+1]×[j, j+1]×[k, k+1], in the
        /// corner order of trilinear().
        void corners(int i, int j, int k, float v[8]) {
            const openvdb::Coord ijk(i, j, k);
            if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
                // All eight corners in one leaf: read its buffer directly. Consecutive cells
                // mostly share a leaf, so its buffer is remembered (the tree is const).
                const openvdb::Coord origin(i & ~7, j & ~7, k & ~7);
                if (origin != mLeafOrigin) {
                    mLeafOrigin = origin;
                    const LeafT* leaf = mAcc.probeConstLeaf(ijk);
                    mLeafData = leaf ? leaf->buffer().data() : nullptr;
                }
                if (mLeafData) {
                    const float* data = mLeafData;
                    const unsigned n = LeafT::coordToOffset(ijk);
                    v[0] = data[n];      v[1] = data[n + 1];
                    v[2] = data[n + 8];  v[3] = data[n + 9];
                    v[4] = data[n + 64]; v[5] = data[n + 65];
                    v[6] = data[n + 72]; v[7] = data[n + 73];
                    return;
                }
            }
            {
                // Corners straddle leaves: probe each distinct leaf once, not each corner.
                openvdb::Coord origins[8];
                const LeafT* leaves[8];
                int count = 0;
                for (int c = 0; c < 8; ++c) {
                    const openvdb::Coord q = ijk.offsetBy((c >> 2) & 1, (c >> 1) & 1, c & 1);
                    const openvdb::Coord origin = q & ~7;
                    int k = 0;
                    while (k < count && origins[k] != origin) ++k;
                    if (k == count) {
                        origins[count] = origin;
                        leaves[count++] = mAcc.probeConstLeaf(q);
                    }
                    v[c] = leaves[k] ? leaves[k]->getValue(q) : mAcc.getValue(q);
                }
            }
        }

    private:
        using LeafT = openvdb::FloatTree::LeafNodeType;
        openvdb::FloatGrid::ConstAccessor mAcc;
        bool mNearest;
        // The leaf of the last interior cell (an origin no leaf has until then).
        openvdb::Coord mLeafOrigin{openvdb::Coord::max()};
        const float* mLeafData = nullptr;
    };

    Sampler sampler() const { return Sampler(mGrid->tree(), mGeometry.interpolation); }

    /// @brief Spans of the ray within [t0, t1] that may hold density (hierarchical DDA).
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const { mHdda.spans(ray, t0, t1, out); }
    /// @brief The same spans: the HDDA's are already at leaf level.
    void coarseSpans(const Ray& ray, double t0, double t1, SpanList& out) const { spans(ray, t0, t1, out); }

private:
    openvdb::FloatGrid::ConstPtr mGrid;
    MediumGeometry mGeometry;
    Hdda mHdda;
};

}  // namespace vdbmarch
