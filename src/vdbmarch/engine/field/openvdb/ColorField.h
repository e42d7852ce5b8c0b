#pragma once
/// @file ColorField.h
/// The colour grid of model.md §8, one channel at a time (a vec3 grid arrives split into
/// three): values NaN/±Inf → 0 and clamped to [0, 1] on load, read by trilinear weights
/// renormalised over the corners whose voxel is active, so that a colour defined where
/// the smoke is leaves no dark fringe where the density's interpolation reaches past it;
/// where no corner is active, the grid's (clamped) background. Includes OpenVDB.
#include <array>
#include <utility>

#include "vdbmarch/core/Affine.h"
#include "vdbmarch/core/openvdb/Grids.h"
#include "vdbmarch/engine/Options.h"
#include "vdbmarch/engine/field/Trilinear.h"

namespace vdbmarch {

class ColorChannel {
public:
    /// `grid` holds clamped values and the channel's active topology; `background` clamped;
    /// `worldToIndex` the inverse of the grid's own transform.
    ColorChannel(openvdb::FloatGrid::ConstPtr grid, const Affine& worldToIndex, float background, Interpolation interp)
        : mGrid(std::move(grid)), mWorldToIndex(worldToIndex), mBackground(background),
          mNearest(interp == Interpolation::Nearest) {}

    const Affine& worldToIndex() const { return mWorldToIndex; }

    /// Per-thread lookup in the channel's index space (not thread-safe; one per thread).
    class Sampler {
    public:
        explicit Sampler(const ColorChannel& c) : mAcc(c.mGrid->tree()), mBackground(c.mBackground), mNearest(c.mNearest) {}

        double at(const Vec3& p) {
            float v;
            if (mNearest) {
                const openvdb::Coord ijk(floorInt(p.x + 0.5), floorInt(p.y + 0.5), floorInt(p.z + 0.5));
                return mAcc.probeValue(ijk, v) ? double(v) : double(mBackground);
            }
            const int bx = floorInt(p.x), by = floorInt(p.y), bz = floorInt(p.z);
            const double f[3] = {p.x - bx, p.y - by, p.z - bz};
            // A cell inside one leaf (7 in 8 of them) reads its corners from that leaf.
            using LeafT = openvdb::FloatTree::LeafNodeType;
            const bool inside = (bx & 7) != 7 && (by & 7) != 7 && (bz & 7) != 7;
            const LeafT* leaf = inside ? mAcc.probeConstLeaf(openvdb::Coord(bx, by, bz)) : nullptr;
            double sum = 0, weights = 0;
            for (int n = 0; n < 8; ++n) {
                const int dx = n >> 2, dy = (n >> 1) & 1, dz = n & 1;
                const openvdb::Coord q(bx + dx, by + dy, bz + dz);
                if (leaf) {
                    const openvdb::Index at = LeafT::coordToOffset(q);
                    if (!leaf->isValueOn(at)) continue;
                    v = leaf->getValue(at);
                } else if (!mAcc.probeValue(q, v)) {
                    continue;
                }
                const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
                sum += w * v;
                weights += w;
            }
            // No active corner (or only corners of weight 0, on a cell face): the background.
            return weights > 0 ? sum / weights : double(mBackground);
        }

    private:
        openvdb::FloatGrid::ConstAccessor mAcc;
        float mBackground;
        bool mNearest;
    };

private:
    openvdb::FloatGrid::ConstPtr mGrid;
    Affine mWorldToIndex;
    float mBackground;
    bool mNearest;
};

/// Three channels, each with its own grid and transform (model.md §8: never resampled).
struct ColorField {
    std::array<ColorChannel, 3> channels;
};

}  // namespace vdbmarch
